# Two entry points, each doing all the set-up on a fresh machine with Python 3.11:
#   make book   build the book (HTML in book/_build/html)
#   make test   run the whole test suite (ruff, pytest, nbval, the browser check)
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

book: $(READY)
	$(BIN)/jupyter-book build --all book
	@echo "The book: $(CURDIR)/book/_build/html/index.html"

test: $(READY)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

bench: $(READY)
	$(BIN)/python -m bench

clean:
	rm -rf book/_build
