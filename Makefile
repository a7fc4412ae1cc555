# MOLADIS: two commands for a fresh machine.
#   make run   -> set up what serving needs (.venv, node_modules, web build), seed the demo, start http://127.0.0.1:8000
#   make test  -> set up what the tests need (system packages too, when root) and run every suite
#   make run-tls -> the same over HTTPS on every address (port 8443), for a phone at the field
# Every step is stamped, so a second run only redoes what changed.

SHELL := /bin/bash
.DEFAULT_GOAL := help
VENV := .venv
PY := $(VENV)/bin/python
HOST ?= 127.0.0.1
PORT ?= 8000
TLS_HOST ?= 0.0.0.0
TLS_PORT ?= 8443

WEB_SOURCES := $(shell find web/src web/public web/index.html web/vite.config.ts -type f 2>/dev/null)

.PHONY: help setup setup-test setup-bench run run-tls test system-packages firmware testees clean \
        bench-accuracy bench-ablation bench-speed bench-identifiability bench-interval

help:
	@echo "make run      install what the app needs and start it on http://$(HOST):$(PORT)"
	@echo "make run-tls  the same over HTTPS for a phone on this network (https://<this machine>:$(TLS_PORT))"
	@echo "make test     install what the tests need and run every suite"
	@echo "make setup    the project set-up alone (.venv, node_modules, web build)"
	@echo "make bench-accuracy | bench-ablation | bench-speed | bench-identifiability | bench-interval   one benchmark (installs the bench package)"

# What serving needs, nothing more: the test set-up (testees, firmware) is in setup-test.
setup: $(VENV)/.stamp $(VENV)/.kernels-stamp web/node_modules/.stamp web/dist/index.html

# pip and npm print their progress: a first run downloads for a minute or two.
$(VENV)/.stamp: requirements.lock server/pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check --progress-bar on -r requirements.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e server
	touch $@

# The pipeline's numba kernels compiled once into their cache (.venv/var/cache/numba, about 20 s),
# so neither the first server start nor the first test pays it; again when the kernels change.
$(VENV)/.kernels-stamp: $(VENV)/.stamp server/moladis/kinematics/fit_kernels.py
	$(PY) -c "from moladis.kinematics import fit_kernels; fit_kernels.warm_up()"
	touch $@

# The benchmark package (bench/moladis_bench: generators, benches, walk probes) and what only it
# needs (scipy, imufusion): for the tests and the bench targets, never for serving.
$(VENV)/.bench-stamp: $(VENV)/.stamp bench/requirements.lock bench/pyproject.toml
	$(PY) -m pip install --disable-pip-version-check --progress-bar on -r bench/requirements.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e bench
	touch $@

setup-bench: $(VENV)/.bench-stamp

# `make bench-accuracy` etc.: one benchmark, writing bench/<which>.md.
bench-accuracy bench-ablation bench-speed bench-identifiability bench-interval: setup-bench
	$(VENV)/bin/moladis bench $(patsubst bench-%,%,$@)

web/node_modules/.stamp: web/package-lock.json
	cd web && npm ci --no-audit --no-fund --progress=true
	touch $@

web/dist/index.html: web/node_modules/.stamp $(WEB_SOURCES)
	@if [ -f web/index.html ]; then cd web && npx vite build --logLevel warn; \
	else mkdir -p web/dist && cp scripts/placeholder.html web/dist/index.html; fi

run: setup
	$(VENV)/bin/moladis demo seed
	$(VENV)/bin/moladis serve --host $(HOST) --port $(PORT)

# HTTPS with this install's own CA (data/tls/ca.pem, made on first use): prints the phone URL,
# a QR code of it and the steps to trust ca.pem on Android. Listens on every address: the
# phone comes over the LAN.
run-tls: setup
	$(VENV)/bin/moladis demo seed
	$(VENV)/bin/moladis serve --tls --host $(TLS_HOST) --port $(TLS_PORT)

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

setup-test: setup setup-bench system-packages firmware testees

test: setup-test
	@bash scripts/run-all-tests.sh

clean:
	rm -rf build web/dist test-artifacts
