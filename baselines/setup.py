"""The build's steps that pyproject.toml cannot say: the version (the crates', from the
repository's ``Cargo.toml``), leave this file out of the package, and copy the baselines'
built-in settings (``configs/aosearch.toml``, ``configs/train_<algo>.toml`` of the repository,
the folder above) into the wheel's ``aosoar_baselines/configs/``. An editable
install reads them from the repository's ``configs/`` instead (``_configs.py``)."""

import os
import runpy

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
FILES = runpy.run_path(os.path.join(HERE, "_configs.py"))["FILES"]


class BuildPy(build_py):
    def find_package_modules(self, package, package_dir):
        # This file sits in the package's folder but is no module of it.
        found = super().find_package_modules(package, package_dir)
        return [m for m in found if m[1] != "setup"]

    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        source = os.path.join(HERE, os.pardir, "configs")
        target = os.path.join(self.build_lib, "aosoar_baselines", "configs")
        self.mkpath(target)
        for name in FILES:
            path = os.path.join(source, name)
            if not os.path.isfile(path):
                raise SystemExit(f"aosoar-baselines: {path} is missing (build from the checkout)")
            self.copy_file(path, os.path.join(target, name))


def cargo_version() -> str:
    """The repository's version, the crates' and the env's (``Cargo.toml``'s
    ``workspace.package.version``): the one source of it."""
    import tomllib

    path = os.path.join(HERE, os.pardir, "Cargo.toml")
    if not os.path.isfile(path):
        raise SystemExit(f"aosoar-baselines: {path} is missing (build from the checkout)")
    with open(path, "rb") as f:
        return tomllib.load(f)["workspace"]["package"]["version"]


setup(version=cargo_version(), cmdclass={"build_py": BuildPy})
