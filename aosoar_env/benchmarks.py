"""The former name of :mod:`aosoar_env.throughput` (the env's throughput, not the policies'
benchmark, which is ``aosoar_baselines.benchmark``): ``python -m aosoar_env.benchmarks`` still
runs it, with a DeprecationWarning."""

import warnings

from .throughput import *  # noqa: F403
from .throughput import main

warnings.warn(
    "aosoar_env.benchmarks is now aosoar_env.throughput", DeprecationWarning, stacklevel=2
)

if __name__ == "__main__":
    raise SystemExit(main())
