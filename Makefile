# Babbler — every entry point a person or CI uses.
#   make run     install what is missing, build the page, start the app on 127.0.0.1:8000
#   make test    install what is missing (Chromium too) and run every test
# Installation is idempotent: stamp files in .stamps/ record what was installed from which lock,
# so a second `make install` with nothing changed takes a second.

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
STAMPS := .stamps
HOST ?= 127.0.0.1
PORT ?= 8000
DB ?= data/babbler.sqlite3
FRONTEND_SOURCES := $(shell find frontend/src frontend/public frontend/index.html frontend/vite.config.ts frontend/tsconfig.json -type f 2>/dev/null)
# A stamp is not enough when what it stands for was deleted by hand: then FORCE the step again.
NPM_PRESENT := $(if $(wildcard frontend/node_modules/.package-lock.json),,FORCE)
DIST_PRESENT := $(if $(wildcard frontend/dist/index.html),,FORCE)
CHROMIUM := /usr/bin/chromium

.PHONY: install install-system install-browser install-postgres run test test-backend test-frontend test-e2e bench clean FORCE

install: $(STAMPS)/python $(STAMPS)/frontend-build

# Debian packages the app needs (python3-venv for the virtualenv, nodejs/npm to build the page, espeak-ng
# for voices that are not the robot's own in the tests and `babbler bench contexts`).
install-system:
	@missing=""; \
	$(PYTHON) -c 'import venv, ensurepip' 2>/dev/null || missing="$$missing python3-venv"; \
	command -v npm >/dev/null || missing="$$missing nodejs npm"; \
	command -v espeak-ng >/dev/null || missing="$$missing espeak-ng"; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

$(STAMPS)/python: requirements.lock backend/pyproject.toml | install-system
	@mkdir -p $(STAMPS)
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) install -q --disable-pip-version-check -r requirements.lock
	$(PIP) install -q --disable-pip-version-check --no-deps --no-build-isolation -e backend
	@touch $@

# node_modules exactly as package-lock.json says (npm ci); the lock is committed.
$(STAMPS)/npm: frontend/package.json frontend/package-lock.json $(NPM_PRESENT) | install-system
	@mkdir -p $(STAMPS)
	cd frontend && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

# Type-check (tsc --noEmit) and bundle the page into frontend/dist (served by `babbler serve`).
$(STAMPS)/frontend-build: $(STAMPS)/npm $(FRONTEND_SOURCES) $(wildcard shared/*.json) $(DIST_PRESENT)
	cd frontend && npm run --silent build
	@touch $@

# Debian's Chromium for the end-to-end tests (Playwright's own browser download cannot work here).
install-browser:
	@test -x $(CHROMIUM) || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium; }

# Debian's PostgreSQL for the store tests: each test session starts a throwaway server with its
# initdb/pg_ctl on a temporary directory (tests/backend/postgres_server.py); nothing runs as a service.
install-postgres:
	@ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql; }

run: install
	$(VENV)/bin/babbler serve --host $(HOST) --port $(PORT) --db $(DB)

test: install install-browser install-postgres
	$(MAKE) --no-print-directory test-backend test-frontend test-e2e

test-backend: install-postgres
	$(VENV)/bin/pytest -q tests/backend

test-frontend: $(STAMPS)/npm
	cd frontend && npm run --silent test

# The built page in Debian's headless Chromium, against the real server (tests/e2e/conftest.py).
test-e2e: install install-browser
	$(VENV)/bin/pytest -q tests/e2e

FORCE:

clean:
	rm -rf $(STAMPS) frontend/dist
