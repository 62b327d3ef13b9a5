# quickhull-lab: `make test` and `make fuzz` bootstrap a fresh machine themselves.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
# make fuzz is about a minute in all: 40 s of cases, shrinking ends <= 10 s later, then the report
SECONDS_BUDGET ?= 40
SHRINK_SECONDS ?= 10
JOBS ?= 2
SEED ?= 1
SYS_PACKAGES := libcgal-dev libgmp-dev libmpfr-dev libboost-dev
CXX_SOURCES := $(shell find hull_impl oracles -name '*.cpp' -o -name '*.h' -o -name 'CMakeLists.txt' 2>/dev/null) CMakeLists.txt

.PHONY: all setup sysdeps test fuzz bench clean

all: test

sysdeps:
	@missing=""; for p in $(SYS_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing system packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	  elif [ -f /usr/include/CGAL/convex_hull_3.h ]; then :; \
	  else \
	    echo "missing system packages for the exact CGAL reference:$$missing"; \
	    echo "  run as root: apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi

$(VENV)/.deps: pyproject.toml | sysdeps
	[ -x $(PY) ] || $(PYTHON) -m venv $(VENV)
	$(PIP) install -q -U pip
	$(PIP) install -q "scikit-build-core>=0.10" "pybind11>=2.12" cmake ninja
	touch $@

$(VENV)/.built: $(VENV)/.deps $(CXX_SOURCES)
	$(PIP) install -q --no-build-isolation -e .
	touch $@

setup: sysdeps $(VENV)/.built

test: setup
	CI=$${CI:-} QHLAB_HYPOTHESIS_PROFILE=$${QHLAB_HYPOTHESIS_PROFILE:-ci} $(PY) -m pytest -q tests

fuzz: setup
	@stamp=$$(date -u +%Y%m%dT%H%M%SZ); mkdir -p runs; \
	$(VENV)/bin/qhlab fuzz --seconds $(SECONDS_BUDGET) --shrink-seconds $(SHRINK_SECONDS) --jobs $(JOBS) --seed $(SEED) --out runs/$$stamp && \
	ln -sfn $$stamp runs/latest && echo "report: runs/latest/report.html"

bench: setup
	for b in bench/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf build $(VENV)
