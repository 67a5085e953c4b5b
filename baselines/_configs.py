"""Where the baselines' own built-in settings are: ``aosearch.toml`` and ``train_<algo>.toml``
of the repository's ``configs/``.

An installed wheel carries copies of them inside the package (``aosoar_baselines/configs/``,
copied in when the wheel is built: ``baselines/setup.py``); in the checkout (an editable install)
they are read from ``configs/`` itself, so that an edit there takes effect at once.
"""

from __future__ import annotations

import os

HERE = os.path.dirname(os.path.abspath(__file__))
# The files a wheel copies in (baselines/setup.py reads this list).
FILES = ("aosearch.toml", "train_ppo.toml", "train_sac.toml")
PACKAGED = os.path.join(HERE, "configs")
CHECKOUT = os.path.normpath(os.path.join(HERE, os.pardir, "configs"))


def builtin(name: str) -> str:
    """The path of the built-in ``configs/<name>``: the wheel's copy if there is one, else the
    checkout's file (returned even if missing, so that reading it names the path)."""
    packaged = os.path.join(PACKAGED, name)
    return packaged if os.path.isfile(packaged) else os.path.join(CHECKOUT, name)
