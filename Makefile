# rlfd-study: the three commands of the README (install, demo, test) and friends.
# `make install` puts the package into a virtual environment, $(VENV) (default .venv; an active
# one, $VIRTUAL_ENV, is used as is), so it works where the system Python is "externally managed"
# (PEP 668, Debian and Ubuntu). The other targets use that environment once it exists, else
# python3 and rlfd-study from PATH (an environment set up another way).
VENV ?= .venv
ifdef VIRTUAL_ENV
VENV := $(VIRTUAL_ENV)
endif
PYTHON ?= $(if $(wildcard $(VENV)/bin/python),$(VENV)/bin/python,python3)
RLFD ?= $(if $(wildcard $(VENV)/bin/rlfd-study),$(VENV)/bin/rlfd-study,rlfd-study)
SHARED ?= $(abspath ../shared)
export MUJOCO_GL ?= egl
export RLFD_MOCAP_DIR ?= $(SHARED)/mocap/cmu
DEBS = chromium libegl1 libgl1 libgl1-mesa-dri libegl-mesa0 libosmesa6 libgles2 fonts-dejavu-core
SMOKE_OUT ?= out/smoke
# a single-node SLURM for tests/test_slurm.py (the test starts munged, slurmctld and slurmd itself)
SLURM_DEBS = slurm-wlm munge

.PHONY: lint install deps slurm-deps demo smoke test bench clean

## install: Debian packages (off-screen GL, chromium for browser tests), then the package with its dev
## extras into the virtual environment $(VENV) (created if missing); packages come from PyPI only
install: deps
	@test -x $(VENV)/bin/python || { echo "creating the virtual environment $(VENV) (python3 -m venv)"; python3 -m venv $(VENV); }
	$(VENV)/bin/python -m pip install -q -e '.[dev]'

deps:
	@missing=""; for p in $(DEBS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	python3 -c 'import ensurepip' 2>/dev/null || missing="$$missing python3-venv"; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; else SUDO=sudo; fi; \
	  echo "installing Debian packages:$$missing"; \
	  $$SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q --no-install-recommends $$missing; \
	fi

## slurm-deps: SLURM and munge, for the test that renders the smoke study through a real SLURM array
slurm-deps:
	$(MAKE) deps DEBS="$(SLURM_DEBS)"

## demo: the main job on the bundled default (offline): render the smoke study, counterbalance it, write its survey
demo:
	$(RLFD) render configs/smoke.yaml --out $(SMOKE_OUT)
	$(RLFD) counterbalance configs/smoke.yaml --out $(SMOKE_OUT)
	$(RLFD) survey configs/smoke.yaml --out $(SMOKE_OUT)/survey

## smoke: demo, then check every output (videos exist, sha256, H.264 frame counts, batch URLs)
smoke: demo
	$(RLFD) manifest check $(SMOKE_OUT)

## test: the whole test suite (real CMU clips from ../shared/mocap/cmu)
test:
	$(PYTHON) -m pytest -q

## lint: ruff's checks and its formatter, then mypy over rlfd_study (all configured in pyproject.toml), read-only
lint:
	$(PYTHON) -m ruff check .
	$(PYTHON) -m ruff format --check .
	$(PYTHON) -m mypy

bench:
	$(PYTHON) benchmarks/bench_engagement.py
	$(PYTHON) benchmarks/bench_render.py
	$(PYTHON) benchmarks/bench_study.py

clean:
	rm -rf out .pytest_cache .hypothesis
