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

# make nightly: a seed per date, so each night draws new cases (NIGHTLY_SEED=K reruns one night)
NIGHTLY_SECONDS ?= 1200
NIGHTLY_LARGE_SECONDS ?= 600
NIGHTLY_SEED ?= $(shell date -u +%Y%m%d)

.PHONY: all setup sysdeps test fuzz nightly bench clean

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

# Every step runs; the target fails if the shipped corpus or the nightly test profile fails.
# Campaign findings do not fail it: they are what the run folders and reports are for.
nightly: setup
	@out=runs/nightly-$(NIGHTLY_SEED); rc=0; \
	$(VENV)/bin/qhlab fuzz --seconds $(NIGHTLY_SECONDS) --jobs $(JOBS) --seed $(NIGHTLY_SEED) \
	  --strategy talk --strategy exact --precision float32 --precision float64 --known corpus --out $$out || rc=1; \
	$(VENV)/bin/qhlab fuzz --case-source qhlab.generators.cases:draw_large_case --timeout 60 \
	  --seconds $(NIGHTLY_LARGE_SECONDS) --jobs $(JOBS) --seed $(NIGHTLY_SEED) --known corpus --out $$out-large || rc=1; \
	$(VENV)/bin/qhlab replay --jobs $(JOBS) corpus/ || rc=1; \
	QHLAB_HYPOTHESIS_PROFILE=nightly $(PY) -m pytest -q tests || rc=1; \
	echo "reports: $$out/report.html $$out-large/report.html"; exit $$rc

bench: setup
	for b in bench/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf build $(VENV)
