# Two commands set everything up on a fresh machine:
#   make demo   - virtual environment, release build, the main job
#   make test   - the same set-up, then the Rust and the Python tests
# Nothing depends on what happens to be installed by hand: the venv is built from PyPI here.

VENV      := .venv
PYTHON    := $(VENV)/bin/python
STAMP     := $(VENV)/.installed
OUT       ?= out
CARGO_ENV := CARGO_TERM_COLOR=never

.PHONY: demo test build lint bench clean

$(STAMP): requirements-dev.txt pyproject.toml
	python3 -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -r requirements-dev.txt
	touch $@

# Release build of the extension into the venv (editable: the package is this folder).
build: $(STAMP)
	$(CARGO_ENV) VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin develop --release --quiet
	@# The start-up hook that registers AOSoar-v0 in every process (a wheel installs it itself).
	$(PYTHON) -c "import shutil, sysconfig; shutil.copy('aosoar_env_gymnasium.pth', sysconfig.get_paths()['purelib'])"
	$(PYTHON) -c "import aosoar_env._core"

demo: build
	$(PYTHON) -m aosoar_env.demo --out $(OUT)

test: build
	$(CARGO_ENV) cargo test --release --workspace --exclude aosoar-py
	$(PYTHON) -m pytest -q

lint: $(STAMP)
	cargo fmt --all -- --check
	$(CARGO_ENV) cargo clippy --release --workspace --all-targets -- -D warnings
	$(VENV)/bin/ruff check aosoar_env tests baselines
	$(VENV)/bin/ruff format --check aosoar_env tests baselines

bench: build
	$(CARGO_ENV) cargo bench --workspace --exclude aosoar-py

clean:
	rm -rf $(VENV) $(OUT)
	cargo clean
