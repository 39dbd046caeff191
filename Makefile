# nlctrl: two commands do everything, each sets itself up first.
#   make lab   - open JupyterLab on the course notebooks
#   make test  - lint, unit tests, and every notebook executed with nbval (pytest --nbval-lax)
# Pick another interpreter with e.g. `make test PYTHON=python3.12`.
# Both install the locked versions of requirements.txt (hashed, made by `make lock`), so
# every student and CI get the same packages all semester.

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
# what the venv installs: the lock by default; test-latest / test-oldest pass their own
REQS   ?= requirements.txt
CHROMIUM ?= /usr/bin/chromium
NB     ?= notebooks
# pytest -k for one notebook: "05_" from NB=05 or NB=notebooks/05_backstepping.ipynb
# (a bare "00" would also pick every test id containing "100")
NB_K    = $(firstword $(subst _, ,$(basename $(notdir $(NB)))))_
# the notebook file(s) NB names: a path as it is, or NB=05 -> notebooks/05_*.ipynb
NB_FILES = $(if $(wildcard $(NB)),$(NB),$(wildcard notebooks/$(NB_K)*.ipynb))
PORT   ?= 8888
# Notebooks run under nbval, one test item per cell in one kernel (Run All); the course's
# plugin (tests/notebooks/nbval_course.py) fails a cell that writes to stderr and runs a
# notebook's questions module (tests/notebooks/test_<stem>.py) after its cells, in its kernel.
# The kernel is this venv's Python, whatever kernels the machine has registered.
NBVAL   ?= --nbval-lax --nbval-current-env --nbval-cell-timeout=300
# two workers; every item of one notebook on one worker (the plugin: one xdist group each)
NB_ARGS ?= -n 2 --dist loadgroup
# JupyterLab refuses to run as root (containers, CI) unless told it may
ROOT_FLAG := $(shell [ "$$(id -u)" = 0 ] && echo --allow-root)

.PHONY: lab test lint unit notebooks test-notebook test-browser test-student-view test-site browser-latency my-copy html venv \
        lock test-latest test-oldest clean help

help:
	@echo "make lab    open JupyterLab on notebooks/ (sets up .venv first)"
	@echo "make test   ruff, unit tests, every notebook under nbval (each cell, then its tests)"
	@echo "make test-notebook NB=05   one notebook: pytest --nbval-lax notebooks/05_*.ipynb"
	@echo "make my-copy  copy the notebooks into my-work/ (never overwritten by updates)"
	@echo "make html     execute the notebooks and build the book (Sphinx) in build/html/"
	@echo "make test-site    the book in headless Chromium (offline): maths, links, search"
	@echo "make test-browser   every notebook in JupyterLab in headless Chromium (needs chromium)"
	@echo "make lock     re-resolve requirements.txt (the hashed lock) from pyproject.toml"
	@echo "make test-latest  the whole suite in .venv-latest with the newest releases allowed"
	@echo "make test-oldest  the whole suite in .venv-oldest at the lower bounds (Python 3.10)"

venv: $(STAMP)

$(STAMP): pyproject.toml $(REQS)
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 10) else 1)' 2>/dev/null || { \
	  echo "nlctrl needs Python >= 3.10, but '$(PYTHON)' is $$($(PYTHON) --version 2>&1)."; \
	  echo "Install a newer Python, or point make at one: make test PYTHON=python3.11"; exit 1; }
	@if [ ! -x "$(BIN)/python" ]; then \
	  $(PYTHON) -m venv "$(VENV)" || { \
	    rm -rf "$(VENV)"; \
	    echo "Could not create a virtual environment with '$(PYTHON) -m venv'."; \
	    echo "On Debian/Ubuntu install it first: sudo apt-get install python3-venv"; exit 1; }; \
	fi
	"$(BIN)/python" -m pip install --quiet --upgrade pip
	"$(BIN)/python" -m pip install --quiet --require-hashes --no-deps -r "$(REQS)"
	"$(BIN)/python" -m pip install --quiet --no-deps -e .
	"$(BIN)/python" -m pip check
	@touch "$(STAMP)"

lab: $(STAMP)
	@dir=notebooks; [ -d my-work ] && dir=my-work; \
	echo "Opening JupyterLab on $$dir/ (Ctrl-C to stop)"; \
	"$(BIN)/jupyter" lab --notebook-dir="$$dir" --port=$(PORT) $(ROOT_FLAG) $(LAB_ARGS)

my-copy: $(STAMP)
	"$(BIN)/python" -m nlctrl_helpers my-copy --course notebooks --dest my-work

# Real-browser tests: JupyterLab on a temporary copy of notebooks/, driven by Playwright
# in the system's Chromium (Debian: apt-get install chromium). Not part of `make test`;
# CI runs it (.ci/run). What a student sees, strictly, per notebook: after Run All no errors
# or stray reprs and page = kernel = documented defaults for every panel; layout at 100 %,
# 150 % and 1366x768 (screenshots in build/browser/); a scripted walkthrough (sliders, the
# next cell, an exercise answered wrongly then rightly). Plus the page checks' own test.
# NB=05 (or NB=notebooks/05_backstepping.ipynb) picks one notebook.
test-browser: $(STAMP)
	@[ -x "$(CHROMIUM)" ] || { echo "Chromium not found at $(CHROMIUM) (Debian: apt-get install chromium; or set CHROMIUM=...)"; exit 1; }
	NLCTRL_CHROMIUM="$(CHROMIUM)" "$(BIN)/pytest" -q -p no:cacheprovider \
	  tests_browser/test_student_view.py tests_browser/test_page_checks.py \
	  $(if $(filter-out notebooks,$(NB)),-k "$(NB_K) or page_checks")

# the former name of the strict suite, which is now test-browser itself
test-student-view: test-browser

browser-latency: $(STAMP)
	NLCTRL_CHROMIUM="$(CHROMIUM)" "$(BIN)/python" benchmarks/browser_latency.py

# The book: launch buttons point at REPO_URL (a GitHub repository), BRANCH, and HUB_URL
# (the class's JupyterHub, for nbgitpuller links; none when empty).
REPO_URL ?=
BRANCH   ?= main
HUB_URL  ?=
html: $(STAMP)
	"$(BIN)/python" -m nlctrl_helpers html --course notebooks --out build/html \
	  --repo-url "$(REPO_URL)" --branch "$(BRANCH)" --hub-url "$(HUB_URL)"

# The book in headless Chromium, offline: pages, maths, images, links, search, launch links.
test-site: $(STAMP)
	@[ -x "$(CHROMIUM)" ] || { echo "Chromium not found at $(CHROMIUM) (Debian: apt-get install chromium; or set CHROMIUM=...)"; exit 1; }
	@[ -f build/html/index.html ] || $(MAKE) --no-print-directory html
	NLCTRL_CHROMIUM="$(CHROMIUM)" "$(BIN)/pytest" -q -p no:cacheprovider tests_site

lint: $(STAMP)
	"$(BIN)/ruff" check .
	"$(BIN)/ruff" format --check .

unit: $(STAMP)
	"$(BIN)/pytest" -q -n 2 tests --ignore=tests/notebooks --doctest-modules nlctrl_helpers

# every notebook (course and solutions) under nbval, with the notebooks' tests
notebooks: $(STAMP)
	"$(BIN)/pytest" -q $(NB_ARGS) $(NBVAL) notebooks tests/notebooks

# one notebook and its tests: make test-notebook NB=05 (or NB=notebooks/05_backstepping.ipynb)
test-notebook: $(STAMP)
	@[ -n "$(NB_FILES)" ] || { echo "No notebook matches NB=$(NB)"; exit 1; }
	"$(BIN)/pytest" -q $(NBVAL) $(NB_FILES)

# `make test` = lint, then unit tests, doctests and every notebook in ONE pytest session on
# the two workers (what `make unit` and `make notebooks` run, without a second start-up):
# the plugin hands out the notebooks first (the largest units, heaviest first) and xdist
# fills the workers with unit tests around them, so neither waits for the other's tail.
test: lint
	"$(BIN)/pytest" -q $(NB_ARGS) $(NBVAL) tests notebooks --doctest-modules nlctrl_helpers

# ---- the lock and the newest / oldest checks --------------------------------------------
# uv resolves (pinned here, so a refresh does not depend on uv's release); pip installs.
UV_VERSION ?= 0.13.15
TOOLS  := .venv-tools
UV     := $(TOOLS)/bin/uv
EXTRAS := --extra test --extra browser --extra docs
# the oldest Python the course supports: python3.10 on PATH, or pyenv's, else $(PYTHON)
OLDEST_PYTHON ?= $(or $(shell for p in python3.10 $$HOME/.pyenv/versions/3.10*/bin/python3.10; do \
  "$$p" -c "" >/dev/null 2>&1 && { echo "$$p"; break; }; done),$(PYTHON))

$(UV):
	$(PYTHON) -m venv "$(TOOLS)"
	"$(TOOLS)/bin/python" -m pip install --quiet "uv==$(UV_VERSION)" packaging

# One universal lock for every Python >= 3.10 and every OS: uv splits a package only where
# a release drops a Python (then each Python minor gets one fixed set).
# `make lock LOCK_UPGRADE=` adds what pyproject.toml gained and keeps every other pin.
LOCK_UPGRADE ?= --upgrade
lock: $(UV) | build/envs
	@# uv keeps the pins of its output file where it can: start from the lock we have
	@[ -f build/envs/lock.txt ] || cp requirements.txt build/envs/lock.txt
	"$(UV)" pip compile pyproject.toml $(EXTRAS) --universal --python-version 3.10 \
	  --generate-hashes $(LOCK_UPGRADE) --custom-compile-command "make lock" --quiet \
	  -o build/envs/lock.txt
	{ echo "# The course's lock: every package it installs, at one version (per Python minor,"; \
	  echo "# where a release drops a Python), with hashes. make lab / make test, Binder"; \
	  echo "# (repo2docker) and JupyterHub all install this file. Do not edit it by hand."; \
	  cat build/envs/lock.txt; } > requirements.txt
	"$(TOOLS)/bin/python" -m nlctrl_helpers.tools.versions lock requirements.txt environment.md

build/envs:
	mkdir -p build/envs

# Newest releases pyproject.toml allows, resolved now for this machine's Python.
test-latest: $(UV) | build/envs
	"$(UV)" pip compile pyproject.toml $(EXTRAS) --python "$$(command -v $(PYTHON))" \
	  --generate-hashes --upgrade --no-header --quiet -o build/envs/latest.txt
	rm -rf .venv-latest
	$(MAKE) --no-print-directory test VENV=.venv-latest REQS=build/envs/latest.txt
	.venv-latest/bin/python -m nlctrl_helpers.tools.versions record newest environment.md \
	  "full make test (lint, unit tests, notebooks)"

# The lower bounds: every direct dependency at the oldest version pyproject.toml allows,
# on the oldest Python (3.10 where it is installed).
test-oldest: $(UV) | build/envs
	"$(UV)" pip compile pyproject.toml $(EXTRAS) --python "$$(command -v $(OLDEST_PYTHON))" \
	  --resolution lowest-direct --generate-hashes --no-header --quiet -o build/envs/oldest.txt
	rm -rf .venv-oldest
	$(MAKE) --no-print-directory test VENV=.venv-oldest REQS=build/envs/oldest.txt \
	  PYTHON=$(OLDEST_PYTHON)
	.venv-oldest/bin/python -m nlctrl_helpers.tools.versions record oldest environment.md \
	  "full make test (lint, unit tests, notebooks)"

clean:
	rm -rf "$(VENV)" .venv-latest .venv-oldest "$(TOOLS)" build .pytest_cache .ruff_cache
