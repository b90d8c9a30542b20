# Two entry points for a fresh machine with Python 3.11: `make book` and `make test`.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CHAPTERS := $(sort $(wildcard chapters/*.ipynb))
NBVAL := --nbval --nbval-current-env --nbval-sanitize-with tests/sanitize.cfg

.PHONY: book results test unit nbval html execute bench clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3"
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[book,test,study]"
	touch $(STAMP)

## make results: produce every derived result of data/results/ from scratch, in dependency order
results: $(STAMP)
	$(BIN)/python -m frictionlib.pipeline

## make book: the derived results from scratch, every chapter re-executed in a fresh kernel, the HTML
book: $(STAMP)
	$(MAKE) --no-print-directory results
	for nb in $(CHAPTERS); do $(MAKE) --no-print-directory execute NB=$$nb; done
	$(MAKE) --no-print-directory html

## make execute NB=chapters/xx.ipynb: re-execute one chapter in place (top to bottom, one kernel)
execute: $(STAMP)
	@echo "executing $(NB)"
	MPLBACKEND=module://matplotlib_inline.backend_inline PYTHONHASHSEED=0 \
	$(BIN)/jupyter nbconvert --to notebook --execute --inplace \
	    --ExecutePreprocessor.timeout=1200 --ExecutePreprocessor.record_timing=False --ExecutePreprocessor.kernel_name=python3 $(NB)

## make html: build the book from the stored outputs, warnings are errors
html: $(STAMP)
	rm -rf _build
	$(BIN)/jupyter-book build . -W -n --keep-going

## make test: unit tests, nbval over every chapter, and the book build from stored outputs
test: $(STAMP)
	$(BIN)/python -m pytest tests -q
	PYTHONHASHSEED=0 $(BIN)/python -m pytest $(NBVAL) chapters -q
	$(MAKE) --no-print-directory html

unit: $(STAMP)
	$(BIN)/python -m pytest tests -q

nbval: $(STAMP)
	PYTHONHASHSEED=0 $(BIN)/python -m pytest $(NBVAL) chapters -q

bench: $(STAMP)
	$(BIN)/python bench/bench_friction.py
	$(BIN)/python bench/bench_loop.py

clean:
	rm -rf _build
