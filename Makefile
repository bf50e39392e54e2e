# Two entry points, each doing all the set-up on a fresh machine with Python 3.11:
#   make book   build the book (HTML in book/_build/html); needs no browser
#   make test   the whole test suite (ruff, the book, pytest with the browser check, nbval
#               strict over the stored notebooks, the results store's check and a sample of
#               it recomputed); installs Chromium first if it is missing
# Both read the committed results store (data/store/, replication.pipeline.store) first, then
# the results cache (.cache/, or $MIMESIS_CACHE if not empty), which they fill; `make clean`
# removes what the cache made in it.
#   make store  refresh the results store (what the book, reproduce and the tests ask for)
#   make verify recompute every stored result from scratch and compare (CI runs it)
# SCHEDULER=tcp://host:8786 runs the sweeps on that Dask scheduler instead of the local cores.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
READY  := $(VENV)/.installed
JOBS   ?= 2
SCHEDULER ?=
ifneq ($(SCHEDULER),)
export MIMESIS_SCHEDULER := $(SCHEDULER)
endif

.PHONY: book test browser bench reproduce clean store verify

$(READY): requirements.txt requirements-book.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt -r requirements-book.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

# Every notebook executed, or its outputs reused when neither its cells nor the library, data
# and pins changed (see book/_config.yml); Sphinx warnings are errors. Heavy results come
# from the results cache. The notebooks to execute run two at a time first
# (replication.pipeline.execution), into the notebook cache the build then reads. The HTML
# is written from scratch (Sphinx never deletes a figure an earlier run wrote, and the
# book's weight counts the whole folder); the notebook cache keeps the executions.
NBCACHE := book/_build/.jupyter_cache
book: $(READY)
	$(BIN)/python -m replication.pipeline.notebook_cache $(NBCACHE)
	$(BIN)/python -m replication.pipeline.execution book
	rm -rf book/_build/html
	$(BIN)/jupyter-book build --all -W -n --keep-going book
	@echo "The book: $(CURDIR)/book/_build/html/notebooks/00_front.html"

# The browser check (tests/test_book.py) needs Chromium: installed with apt-get when missing,
# as root or with passwordless sudo; otherwise stop, naming the command to run.
browser:
	@for name in chromium chromium-browser google-chrome; do \
	    command -v $$name >/dev/null && exit 0; \
	done; \
	if ! command -v apt-get >/dev/null; then \
	    echo "make test: Chromium is missing (the browser check needs it) and there is no" \
	         "apt-get here: install Chromium with your system's package manager," \
	         "then re-run make test." >&2; exit 1; \
	fi; \
	if [ "$$(id -u)" -eq 0 ]; then sudo=; \
	elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then sudo=sudo; \
	else \
	    echo "make test: Chromium is missing (the browser check needs it). Install it with" \
	         "'sudo apt-get install -y chromium', then re-run make test." >&2; exit 1; \
	fi; \
	echo "make test: installing Chromium: apt-get install -y chromium"; \
	$$sudo apt-get update -qq && \
	DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -qq chromium >/dev/null || { \
	    echo "make test: 'apt-get install -y chromium' failed; install Chromium by hand," \
	         "then re-run make test." >&2; exit 1; }

# pytest on both cores: a test file stays on one worker (module fixtures, screenshots);
# nbval keeps each notebook's cells together on one worker (--dist loadscope).
# The tests and the notebooks record the results they ask for (MIMESIS_RECORD); the store
# must hold every one, current (else the check names them and `make store`); then a sample
# of stored entries (MuJoCo trials, a trained model, a GA run) is recomputed and compared.
RECORD := $(CURDIR)/.store-record
STORE_TASKS := $(BIN)/python -m replication.pipeline.store_tasks
PYTEST_ALL := $(BIN)/python -m pytest -n $(JOBS) --dist loadfile
NBVAL_ALL  := $(BIN)/python -m pytest -n $(JOBS) --dist loadscope --nbval --nbval-current-env \
	--nbval-sanitize-with tests/nbval_sanitize.cfg notebooks
test: $(READY) browser
	$(BIN)/ruff check .
	$(MAKE) --no-print-directory book
	rm -rf $(RECORD)/test
	MIMESIS_RECORD=$(RECORD)/test $(PYTEST_ALL)
	MIMESIS_RECORD=$(RECORD)/test $(NBVAL_ALL)
	$(STORE_TASKS) check $(RECORD)/test
	$(STORE_TASKS) sample

# The results store rewritten from what make reproduce, the book, the tests and the notebooks
# ask for (each entry kept if current and intact, else read from the results cache or
# computed); whole or not at all, an entry no one asks for any more pruned.
store: $(READY) browser
	rm -rf $(RECORD)/store && mkdir -p $(RECORD)/store
	MIMESIS_RECORD=$(RECORD)/store $(MAKE) --no-print-directory reproduce
	MIMESIS_RECORD=$(RECORD)/store $(MAKE) --no-print-directory book
	MIMESIS_RECORD=$(RECORD)/store $(PYTEST_ALL)
	MIMESIS_RECORD=$(RECORD)/store $(NBVAL_ALL)
	$(STORE_TASKS) write $(RECORD)/store

# Every stored entry recomputed from scratch (the store off, an empty temporary results
# cache), compared exactly; names each that differs. SCHEDULER= runs its sweeps on Dask.
verify: $(READY)
	$(STORE_TASKS) verify

# Every results file without the book: Huang's Tables I-IV and figures with their companions,
# the instruction sessions and four-way grids (data/results/), and the Inamura results
# (data/results/inamura/). Each command writes its files whole or not at all. Huang's
# tables are written --ungated: even when the positive controls fail (chapter 1), with
# data/results/gate.txt naming each failing control; the chapters then fold those tables away.
reproduce: $(READY)
	$(BIN)/python -m replication reproduce --ungated $(if $(SCHEDULER),--scheduler $(SCHEDULER))
	$(BIN)/python -m replication instruct --write
	$(BIN)/python -m replication.inamura.generation_study
	$(BIN)/python -m replication.inamura.development_study
	$(BIN)/python -m replication.inamura.loop_sweep
	$(BIN)/python -m replication.inamura

bench: $(READY)
	$(BIN)/python -m bench

# The built book and the results cache, whose path is read from the environment (never pasted
# into the command). The cache is cleaned by replication.pipeline.cache_files (standard library
# only, so no environment is needed): only a folder replication.pipeline.cache tagged (CACHEDIR.TAG with
# its id), and in it only the files the cache made, listed; any other file is kept and named.
# A folder that is not a tagged cache is refused, and nothing is removed (book/_build neither).
HERE := $(dir $(abspath $(lastword $(MAKEFILE_LIST))))
clean:
	@python=$(if $(wildcard $(HERE)$(BIN)/python),$(HERE)$(BIN)/python,$(PYTHON)); \
	PYTHONPATH="$(HERE)" $$python -m replication.pipeline.cache_files "$${MIMESIS_CACHE:-.cache}" \
	    && echo "rm -rf book/_build" && rm -rf -- book/_build
