# One entry point for every habit: the README, CI and the hooks call these targets.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
CARGO ?= cargo

.PHONY: install build test lint fmt bench demo clean

# Creates .venv at the repository root and installs what the project needs into it.
$(VENV)/.installed: Makefile
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "ruff>=0.6"
	touch $@

install: $(VENV)/.installed

build:
	$(CARGO) build --release

test:
	$(CARGO) test --release

lint: install
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

fmt: install
	$(CARGO) fmt --all
	$(VENV)/bin/ruff format .

bench:
	$(CARGO) bench -p colav-env

demo:
	$(CARGO) run --release -p colav-env --example plant_demo

clean:
	$(CARGO) clean
	rm -rf $(VENV)
