# tribodem: one-command set-up, demo, tests and checks on Debian 12.
#   make demo   set everything up, then run the main job on the small default case
#   make test   set everything up, then run the test suite
#   make lint   ruff (lint + format check), mypy, plugin warnings
# Set-up is idempotent: Debian packages are installed only when missing (needs root or sudo),
# the virtual environment .venv is created once, the plugin is rebuilt only when its sources change
# (`tribodem build-plugin`, into $TRIBODEM_PLUGIN_BUILD or ~/.local/share/tribodem/plugin-build,
# never into the source tree).

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
DEB_PACKAGES := liggghts libliggghts-dev libopenmpi-dev openmpi-bin cmake g++ make python3-venv
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
DEMO_RUN ?= runs/quick

.PHONY: setup system venv plugin demo test lint clean

setup: system venv plugin

system:
	@missing=""; for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $@

venv: $(VENV)/.installed

plugin: venv
	@if [ -f liggghts_plugin/CMakeLists.txt ]; then $(VENV)/bin/tribodem build-plugin; fi

demo: setup
	$(VENV)/bin/tribodem run cases/quick.toml -o $(DEMO_RUN) --force

test: setup
	$(VENV)/bin/pytest -q

lint: venv
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/ruff format --check src tests benchmarks
	$(VENV)/bin/mypy
	cmake -S liggghts_plugin -B build/lint-plugin -DTRIBO_WERROR=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build build/lint-plugin -j 2

clean:
	rm -rf $(VENV) liggghts_plugin/build build  # liggghts_plugin/build: where older versions built
