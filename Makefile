# MOLADIS: two commands for a fresh machine.
#   make run   -> set up the project (.venv, node_modules, web build) and start http://127.0.0.1:8000
#   make test  -> set up what the tests need (system packages too, when root) and run every suite
# Every step is stamped, so a second run only redoes what changed.

SHELL := /bin/bash
.DEFAULT_GOAL := help
VENV := .venv
PY := $(VENV)/bin/python
HOST ?= 127.0.0.1
PORT ?= 8000

WEB_SOURCES := $(shell find web/src web/public web/index.html web/vite.config.ts -type f 2>/dev/null)

.PHONY: help setup setup-test run test system-packages firmware testees clean

help:
	@echo "make run    install what the app needs and start it on http://$(HOST):$(PORT)"
	@echo "make test   install what the tests need and run every suite"
	@echo "make setup  the project set-up alone (.venv, node_modules, web build)"

setup: $(VENV)/.stamp web/node_modules/.stamp web/dist/index.html testees

$(VENV)/.stamp: requirements.lock server/pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e server
	touch $@

web/node_modules/.stamp: web/package-lock.json
	cd web && npm ci --no-audit --no-fund --loglevel=error
	touch $@

web/dist/index.html: web/node_modules/.stamp $(WEB_SOURCES)
	@if [ -f web/index.html ]; then cd web && npx vite build --logLevel warn; \
	else mkdir -p web/dist && cp scripts/placeholder.html web/dist/index.html; fi

run: setup
	$(VENV)/bin/moladis demo seed
	$(VENV)/bin/moladis serve --host $(HOST) --port $(PORT)

# System packages the tests need (Chromium, PostgreSQL, the Arm cross compiler).
system-packages:
	@bash scripts/install-system-packages.sh

firmware: system-packages
	cmake -S firmware -B build/firmware -DCMAKE_BUILD_TYPE=Debug >/dev/null
	cmake --build build/firmware -j2

# The conformance testees (tests/conformance/testee-*): the TS bundle, and the C++ testee alone
# (the full firmware build is left to `make test`).
testees: web/node_modules/.stamp
	@bash scripts/build-testees.sh

setup-test: setup system-packages firmware

test: setup-test
	@bash scripts/run-all-tests.sh

clean:
	rm -rf build web/dist test-artifacts
