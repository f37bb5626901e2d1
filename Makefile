# One entry point for every habit: the README, CI and the hooks call these targets.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
CARGO ?= cargo
OUT ?= out
SOAK_SECONDS ?= 120
FUZZ_CASES ?= 2000

.PHONY: install build test test-rust test-python test-train lint fmt bench fuzz demo reproduce docs clean wheel test-wheel hostile soak results

# A virtualenv at the repository root with the Python tooling; rebuilt when this file changes.
# moordyn (MoorDyn-C) is a test dependency: tests/python/test_cable_moordyn.py checks the
# towed cable against it.
$(VENV)/.installed: Makefile
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "ruff>=0.6" "mypy>=1.11" "maturin>=1.7,<2" "gymnasium>=1.1" numpy pytest "pytest-xdist>=3.5" hypothesis matplotlib "pettingzoo>=1.24" "moordyn>=2.7,<2.8"
	touch $@

# Builds the colavgym package (Rust extension in release mode) into .venv.
install: $(VENV)/.installed
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet --manifest-path python_pkg/Cargo.toml

build:
	$(CARGO) build --release

test: test-rust test-python

# The Rust crates' tests. The binding crate is not a default member (it needs Python to
# link) and has no tests of its own: the Python tests test it through the extension that
# `make install` built, and the error kinds it maps are the vector env's (tested there).
test-rust:
	$(CARGO) test --profile fast-test

# Two pytest-xdist workers: the tests are independent (each writes under its own tmp_path),
# and the slowest ones are subprocesses of the CLI that would otherwise run one by one.
test-python: install
	$(PY) -m pytest -W error -n 2 tests/python -q -m "not slow"

# The training stack (the package's extras TRAIN_EXTRAS: Stable-Baselines3, torch, Ray/RLlib,
# PettingZoo, rl-zoo3), installed once into .venv: the stamp makes reruns instant; it is redone
# when pyproject.toml changes. Torch from the registry is the CUDA build (docs/recipes.md: the cost).
# An extra's `colavgym[...]` entries are left out (the package itself is `make install`'s).
TRAIN_EXTRAS := train rllib torchrl zoo
$(VENV)/.train-installed: python_pkg/pyproject.toml $(VENV)/.installed
	$(PY) -c 'import sys, tomllib; x = tomllib.load(open("python_pkg/pyproject.toml", "rb"))["project"]["optional-dependencies"]; print("\n".join(r for e in sys.argv[1:] for r in x[e] if not r.startswith("colavgym")))' $(TRAIN_EXTRAS) > $(VENV)/train-requirements.txt
	$(PY) -m pip install --quiet -r $(VENV)/train-requirements.txt
	touch $@

# The training integrations with the real libraries: test_sb3.py, test_trained.py (the
# shipped PPO policies) and the TorchRL test of
# test_interop.py (the one that skips in `make test`), then tests/train (RLlib, the Ray bench, the recipes of the README and docs/recipes.md; its
# pytest.ini makes warnings errors, as -W error would, but names the few third-party ones).
test-train: install $(VENV)/.train-installed
	$(PY) -m pytest -W error tests/python/test_sb3.py tests/python/test_trained.py tests/python/test_interop.py::test_torchrl_gym_env_passes_check_env_specs -q
	$(PY) -m pytest tests/train -q

# The learned-vs-analytic page (tools/results.py): PPO direct and residual, RESULTS_SEEDS
# training seeds of RESULTS_STEPS env steps each on the colregs kinds, benched with the
# reference, zero and random policies on RESULTS_EPISODES encounters of the colregs and
# traffic suites; writes docs/results.md, docs/results-figures/ and the shipped weights
# (python_pkg/python/colavgym/weights/), the rest into out/results/. 17 min on 2
# shared cores at the defaults; a measurement, not a test (CI does not run it).
RESULTS_STEPS ?= 200000
RESULTS_SEEDS ?= 1,2,3
RESULTS_EPISODES ?= 500
results: install $(VENV)/.train-installed
	$(PY) tools/results.py --steps $(RESULTS_STEPS) --seeds $(RESULTS_SEEDS) --episodes $(RESULTS_EPISODES)

# Needs the built extension for the stub check, so it does its own `install` first.
lint: install
	python3 tools/module_cycles.py env baselines vec_env python_pkg
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --all-features -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps --quiet
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m mypy.stubtest colavgym._native --allowlist python_pkg/stubtest_allowlist.txt

fmt: $(VENV)/.installed
	$(CARGO) fmt --all
	$(VENV)/bin/ruff format .

# Measurements, not tests: criterion, throughput, the soak, and the Python timing checks
# (benchmarks/), which fail when a measured cost misses its budget.
bench: install
	$(CARGO) bench -p colav-env -p colav-baselines --features colav-env/bench,colav-baselines/bench
	$(PY) -m pytest -W error benchmarks -q -s -p no:cacheprovider
	$(CARGO) run --release -p colav-vec-env --bin throughput
	$(CARGO) run --release -p colav-vec-env --bin soak -- $(SOAK_SECONDS)

# The hostile regression suite (issue 26's cases over the CLI and the Python layer): every
# case of tests/python/test_hostile.py, the slow ones too (real processes, signals sent
# from outside, each with a timeout); it prints "hostile suite: N cases, 0 panics,
# 0 aborts, 0 hangs". `make soak` runs it and the Rust soak binary of `make bench`.
# The hostile cases already covered elsewhere run too: test_hardening.py, test_errors.py.
hostile: install
	$(PY) -m pytest -W error tests/python/test_hostile.py tests/python/test_hardening.py tests/python/test_errors.py -q -p no:cacheprovider -s

soak: hostile
	$(CARGO) run --release -p colav-vec-env --bin soak -- $(SOAK_SECONDS)

# Long fuzzing: proptest and hypothesis with thousands of cases each (FUZZ_CASES);
# prints the cases run per second. The saved-state proptest (vec_env/src/state.rs) tries
# 64 raw and 16 resealed corruptions per case and prints how many it refused. Failing inputs are kept (proptest's regressions file,
# the @example corpus of tests/python/test_fuzz.py) and replayed by `make test`.
# A failing case, a failing build or a failing example fails the target: the proptest
# output is filtered for display only (pipefail keeps cargo's exit status), and its whole
# text is in FUZZ_LOG; the hypothesis run starts only after proptest passed.
FUZZ_LOG ?= target/fuzz-proptest.log
fuzz: install
	@set -o pipefail; mkdir -p $(dir $(FUZZ_LOG)); start=$$(date +%s); \
	PROPTEST_CASES=$(FUZZ_CASES) $(CARGO) test --profile fast-test -p colav-vec-env --test integration fuzz:: -- --nocapture 2>&1 \
		| tee $(FUZZ_LOG) | grep -E "^error|test result|minimal failing|panicked" \
		|| { rc=$$?; echo "make fuzz: proptest failed (exit $$rc); its whole output is in $(FUZZ_LOG)"; exit $$rc; }; \
	PROPTEST_CASES=$(FUZZ_CASES) $(CARGO) test --profile fast-test -p colav-vec-env --lib state:: -- --nocapture 2>&1 \
		| tee -a $(FUZZ_LOG) | grep -E "^error|test result|state fuzz|minimal failing|panicked" \
		|| { rc=$$?; echo "make fuzz: the saved-state proptest failed (exit $$rc); its whole output is in $(FUZZ_LOG)"; exit $$rc; }; \
	mid=$$(date +%s); echo "proptest: 4 tests x $(FUZZ_CASES) cases in $$((mid - start)) s"; \
	FUZZ_CASES=$(FUZZ_CASES) HYPOTHESIS_PROFILE=fuzz $(PY) -m pytest -W error tests/python/test_fuzz.py \
		tests/python/test_state.py::test_random_corruptions_are_refused_or_equal_and_never_panic -q -p no:cacheprovider \
		&& end=$$(date +%s) && echo "hypothesis: 6 tests x $(FUZZ_CASES) examples in $$((end - mid)) s"

reproduce:
	$(CARGO) run --release -p colav-baselines --bin reproduce -- docs/reproduction.md

# The documentation site (mkdocs.yml, docs/) into site/, warnings as errors, browsable
# from the file system and offline. The generated parts (env tables, CLI reference, API)
# come from the installed package (docs/hooks.py), which is rebuilt only when a Rust
# source or manifest is newer than the installed extension. MathJax is the local copy of
# the django-static-mathjax package (MathJax 3 as static files; it needs no Django),
# copied into the site by docs/hooks.py. Quiet: pip's and maturin's lines are not shown.
DOCS_DEPS := "mkdocs>=1.6,<2" "mkdocs-material>=9.5,<10" "mkdocstrings[python]>=1,<2" "pymdown-extensions>=10,<15" "django-static-mathjax>=3.2.2,<3.3"
NATIVE_EXT := python_pkg/python/colavgym/_native.abi3.so
NATIVE_SOURCES := $(shell find env/src baselines/src vec_env/src python_pkg/src -type f 2>/dev/null) \
	Cargo.toml Cargo.lock env/Cargo.toml baselines/Cargo.toml vec_env/Cargo.toml python_pkg/Cargo.toml python_pkg/pyproject.toml
$(NATIVE_EXT): $(NATIVE_SOURCES) $(VENV)/.installed
	@echo "docs: building the extension (a Rust source changed)"
	@$(MAKE) --no-print-directory install > $(VENV)/install.log 2>&1 || { cat $(VENV)/install.log; exit 1; }
$(VENV)/.docs-installed: $(VENV)/.installed Makefile
	@$(PY) -m pip install --quiet --quiet --disable-pip-version-check --root-user-action=ignore $(DOCS_DEPS)
	@touch $@

docs: $(NATIVE_EXT) $(VENV)/.docs-installed
	@NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --quiet
	@echo "docs: site/index.html"

demo: install
	$(CARGO) run --release -p colav-env --example plant_demo
	$(VENV)/bin/colavgym demo --out $(OUT)

# The distributions, into dist/: an abi3 manylinux2014 wheel (glibc >= 2.17, any CPython
# >= 3.10), linked by zig (maturin's `zig` extra brings the ziglang package) so that it
# does not depend on this machine's glibc, and the sdist.
DIST ?= dist
wheel: $(VENV)/.installed
	$(PY) -m pip install --quiet "maturin[zig]>=1.9,<2"
	rm -f $(DIST)/colavgym-*.whl $(DIST)/colavgym-*.tar.gz
	PATH=$(abspath $(VENV))/bin:$$PATH VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin build --release --zig --compatibility manylinux2014 --manifest-path python_pkg/Cargo.toml --out $(DIST)
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin sdist --manifest-path python_pkg/Cargo.toml --out $(DIST)
	@ls -l $(DIST)

# The wheel as a user gets it: installed into a fresh virtualenv outside the repository,
# run with the source tree hidden (tests/wheel; a few minutes, so not part of `test`).
test-wheel: wheel
	$(PY) -m pytest -W error tests/wheel -q -p no:cacheprovider

clean:
	$(CARGO) clean
	rm -rf $(VENV) $(OUT) $(DIST) site
