# twm-emu: `make demo` and `make test` are the whole set-up on a fresh machine (both run `make setup` first).
SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV := .venv
PY := $(VENV)/bin/python
# Run venv tools with no ROS environment leaking in from the calling shell (a sourced ROS setup.bash or
# another venv's ROS bootstrap would mix two ROS installations).
VENV_ENV := env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE -u LD_LIBRARY_PATH -u PYTHONPATH -u AMENT_PREFIX_PATH \
	-u CMAKE_PREFIX_PATH -u COLCON_PREFIX_PATH
# Extra pytest arguments, e.g. make test PYTEST_ARGS='-k smoke -x'
PYTEST_ARGS ?=

.PHONY: help setup maps test lint pytest demo lock clean

# Operating-point maps the tests and the demo run on: built once (minutes), cached by content in the one
# cache the nodes, the engine and the tests read (~/.cache/twm-emu/maps, or $TWM_MAP_CACHE), rebuilt only when
# a preset or the map code changes. The demo needs the first one only.
MAPS ?= usr60:nom usr60:0.115
DEMO_MAPS ?= usr60:nom

help:
	@echo "make demo    set up if needed, then the main job: run the default scenario headless, record, convert, summarise"
	@echo "make test    set up if needed, then ruff and the whole pytest suite"
	@echo "make setup   create .venv and install everything, pinned (idempotent, fast when up to date)"
	@echo "make maps    build the operating-point maps of the USR60 (nom and 0.115 in rotors) if not cached"
	@echo "make lint    ruff only"
	@echo "make lock    re-resolve requirements/requirements.in into requirements/requirements.lock"
	@echo "make clean   remove .venv (and with it the twm_msgs build)"

setup:
	@bash scripts/setup.sh

maps: setup
	$(VENV_ENV) $(VENV)/bin/twm maps build $(MAPS)

lint: setup
	$(VENV_ENV) $(VENV)/bin/ruff check .

pytest: setup
	$(VENV_ENV) TWM_FORBID_SKIPS=1 $(PY) -m pytest $(PYTEST_ARGS)

test: setup
	$(VENV_ENV) $(VENV)/bin/ruff check .
	$(MAKE) --no-print-directory maps
	$(VENV_ENV) TWM_FORBID_SKIPS=1 $(PY) -m pytest $(PYTEST_ARGS)

demo: setup
	$(VENV_ENV) $(VENV)/bin/twm maps build $(DEMO_MAPS)
	$(VENV_ENV) $(VENV)/bin/twm demo

lock:
	bash scripts/lock.sh

clean:
	rm -rf $(VENV)
