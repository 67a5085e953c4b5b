import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
CFD_DIR = pathlib.Path(
    os.environ.get("AOSOAR_CFD_DIR", REPO.parent / "shared" / "data" / "ojf-cfd")
)


@pytest.fixture
def cfd_dir():
    if not (CFD_DIR / "2d_ojf_213_8.5.csv").is_file():
        pytest.skip(f"shared CFD fields not found in {CFD_DIR} (set AOSOAR_CFD_DIR)")
    return CFD_DIR
