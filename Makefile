# nlctrl: two commands do everything, each sets itself up first.
#   make lab   - open JupyterLab on the course notebooks
#   make test  - lint, unit tests, and every notebook executed under nbval
# Pick another interpreter with e.g. `make test PYTHON=python3.12`.

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
BSTAMP := $(VENV)/.browser-stamp
CHROMIUM ?= /usr/bin/chromium
NB     ?= notebooks
PORT   ?= 8888
# Notebook runs: two workers, one notebook per worker at a time.
NBVAL_ARGS ?= -n 2 --dist loadfile
# JupyterLab refuses to run as root (containers, CI) unless told it may
ROOT_FLAG := $(shell [ "$$(id -u)" = 0 ] && echo --allow-root)

.PHONY: lab test lint unit notebooks test-notebook test-browser browser-latency my-copy html venv clean help

help:
	@echo "make lab    open JupyterLab on notebooks/ (sets up .venv first)"
	@echo "make test   ruff, unit tests, every notebook under nbval"
	@echo "make test-notebook NB=notebooks/05_backstepping.ipynb   one notebook"
	@echo "make my-copy  copy the notebooks into my-work/ (never overwritten by updates)"
	@echo "make html     execute the notebooks and render the static HTML book in build/html/"
	@echo "make test-browser   every notebook in JupyterLab in headless Chromium (needs chromium)"

venv: $(STAMP)

$(STAMP): pyproject.toml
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
	"$(BIN)/python" -m pip install --quiet -e ".[test]"
	@touch "$(STAMP)"

lab: $(STAMP)
	@dir=notebooks; [ -d my-work ] && dir=my-work; \
	echo "Opening JupyterLab on $$dir/ (Ctrl-C to stop)"; \
	"$(BIN)/jupyter" lab --notebook-dir="$$dir" --port=$(PORT) $(ROOT_FLAG) $(LAB_ARGS)

my-copy: $(STAMP)
	"$(BIN)/python" -m nlctrl_helpers my-copy --course notebooks --dest my-work

$(BSTAMP): $(STAMP)
	"$(BIN)/python" -m pip install --quiet -e ".[test,browser]"
	@touch "$(BSTAMP)"

# Real-browser tests: JupyterLab on a temporary copy of notebooks/, driven by Playwright
# in the system's Chromium (Debian: apt-get install chromium). Not part of `make test`.
test-browser: $(BSTAMP)
	@[ -x "$(CHROMIUM)" ] || { echo "Chromium not found at $(CHROMIUM) (Debian: apt-get install chromium; or set CHROMIUM=...)"; exit 1; }
	NLCTRL_CHROMIUM="$(CHROMIUM)" "$(BIN)/pytest" -q -p no:cacheprovider tests_browser

browser-latency: $(BSTAMP)
	NLCTRL_CHROMIUM="$(CHROMIUM)" "$(BIN)/python" benchmarks/browser_latency.py

html: $(STAMP)
	"$(BIN)/python" -m nlctrl_helpers html --course notebooks --out build/html

lint: $(STAMP)
	"$(BIN)/ruff" check .
	"$(BIN)/ruff" format --check .

unit: $(STAMP)
	"$(BIN)/pytest" -q -n 2 tests --doctest-modules nlctrl_helpers

notebooks: $(STAMP)
	"$(BIN)/pytest" -q --nbval-lax --nbval-current-env $(NBVAL_ARGS) notebooks

test-notebook: $(STAMP)
	"$(BIN)/pytest" -q --nbval-lax --nbval-current-env $(NB)

test: lint unit notebooks

clean:
	rm -rf "$(VENV)" build .pytest_cache .ruff_cache
