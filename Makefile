# Two entry points, each doing all the set-up on a fresh machine with Python 3.11:
#   make book   build the book (HTML in book/_build/html)
#   make test   run the whole test suite (ruff, the book, pytest with the browser check,
#               nbval strict over the stored notebooks)
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
READY  := $(VENV)/.installed

.PHONY: book test bench reproduce clean

$(READY): requirements.txt pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -r requirements.txt
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $@

# Every notebook executed; Sphinx warnings are errors. The browser check needs the book.
book: $(READY)
	$(BIN)/jupyter-book build --all -W -n --keep-going book
	@echo "The book: $(CURDIR)/book/_build/html/notebooks/01_introduction.html"

test: $(READY)
	$(BIN)/ruff check .
	$(MAKE) --no-print-directory book
	$(BIN)/python -m pytest
	$(BIN)/python -m pytest --nbval --nbval-current-env \
		--nbval-sanitize-with tests/nbval_sanitize.cfg notebooks

# Tables I-IV and Figures 6, 7, 9, 10 as CSV and PNG in data/results/, without the book.
reproduce: $(READY)
	$(BIN)/python -m replication reproduce

bench: $(READY)
	$(BIN)/python -m bench

clean:
	rm -rf book/_build
