# Two commands set everything up on a fresh machine:
#   make demo   - virtual environment, release build, the main job
#   make test   - the same set-up, then the Rust and the Python tests
#   make wheel-smoke - the two wheels installed in a fresh venv, run outside the checkout
# Nothing depends on what happens to be installed by hand: the venv is built from PyPI here.

VENV      := .venv
PYTHON    := $(VENV)/bin/python
STAMP     := $(VENV)/.installed
OUT       ?= out
CARGO_ENV := CARGO_TERM_COLOR=never

.PHONY: demo test build lint bench soak wheel-smoke clean

# The registry's packages, then the baselines (aosoar_baselines, editable: the package is
# baselines/; their dependencies are the registry's packages, and aosoar-env is `build`).
$(STAMP): requirements-dev.txt pyproject.toml baselines/pyproject.toml baselines/setup.py
	python3 -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -r requirements-dev.txt
	$(PYTHON) -m pip install --quiet --no-deps -e ./baselines
	touch $@

# Release build of the extension into the venv (editable: the package is this folder).
build: $(STAMP)
	$(CARGO_ENV) VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin develop --release --quiet
	@# The start-up hook that registers AOSoar-v0 in every process (a wheel installs it itself).
	$(PYTHON) -c "import shutil, sysconfig; shutil.copy('aosoar_env_gymnasium.pth', sysconfig.get_paths()['purelib'])"
	$(PYTHON) -c "import aosoar_env._core"

demo: build
	$(PYTHON) -m aosoar_baselines.demo --out $(OUT)

test: build
	$(CARGO_ENV) cargo test --release --workspace --exclude aosoar-py
	$(PYTHON) -m pytest -q

lint: build
	cargo fmt --all -- --check
	$(CARGO_ENV) cargo clippy --release --workspace --all-targets -- -D warnings
	$(VENV)/bin/ruff check aosoar_env tests baselines
	$(VENV)/bin/ruff format --check aosoar_env tests baselines
	@# The type stubs (_core.pyi) against the built extension.
	$(PYTHON) -m mypy.stubtest aosoar_env._core

bench: build
	$(CARGO_ENV) cargo bench --workspace --exclude aosoar-py

# 10^6 random decisions across the built-in tasks and 10^4 generated configurations, counting
# panics, non-finite values, hangs and memory growth (docs/reliability.md; ~45 min on 2 cores).
# Smaller: make soak SOAK="--decisions 1e5 --configs 1e3".
SOAK ?= --decisions 1e6 --configs 1e4
soak:
	$(CARGO_ENV) cargo run --release -p aosoar-env --example soak -- $(SOAK)

# Both wheels (aosoar-env, aosoar-baselines) into a fresh venv outside the checkout, then
# documented commands run there (.ci/wheel-smoke).
wheel-smoke: $(STAMP)
	$(CARGO_ENV) .ci/wheel-smoke

clean:
	rm -rf $(VENV) $(OUT)
	cargo clean
