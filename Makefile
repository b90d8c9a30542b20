# Two entry points for a fresh machine with Python 3.11: `make book` and `make test`.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CHAPTERS := $(sort $(wildcard chapters/*.ipynb))
NBVAL := --nbval --nbval-current-env --nbval-sanitize-with tests/sanitize.cfg
# MathJax is served by the book itself (no CDN): a pinned release from the npm registry,
# checked against its sha256, unpacked into the untracked _vendor/ (html_static_path in _config.yml)
MATHJAX_VERSION := 3.2.2
MATHJAX_SHA256 := 1b9c0a1c44df864e915690558e72adb9cc5203360daefd385084ced3b6c64c09
MATHJAX := _vendor/mathjax/tex-chtml.js
HTML := _build/html
# The same floating-point results on every x86_64 machine: NumPy's AVX-512 code paths off (they
# round some functions differently from the AVX2 ones), OpenBLAS on one kernel family and one
# thread (its kernels and thread splits differ by CPU). The pipeline's optimisers and the
# friction-limited oscillations of the P loops amplify a last-bit difference into visible ones.
export NPY_DISABLE_CPU_FEATURES := X86_V4 AVX512_ICL AVX512_SPR
export OPENBLAS_NUM_THREADS := 1
ifneq ($(shell grep -qw avx2 /proc/cpuinfo 2>/dev/null && echo yes),)
export OPENBLAS_CORETYPE := Haswell
endif

.PHONY: book results test unit nbval html browser mathjax execute bench clean study lab

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3"
	$(BIN)/python -m pip install --quiet -c constraints.txt -e ".[book,test,study]"
	touch $(STAMP)

## make results: rerun the pipeline steps whose inputs, code or upstream products changed since
## data/results/manifest.json recorded them (it names each and why; nothing stale: done in seconds);
## make results FORCE=1: every step from scratch; make results PLAN=1: only say what is stale
results: $(STAMP)
	$(BIN)/python -m frictionlib.book.pipeline $(if $(FORCE),--force) $(if $(PLAN),--plan)

## make study: the study of plausible setups (chapter 10) into data/study/ (a LocalCluster of 2 workers,
## or the dask scheduler named by FRICTIONLIB_DASK_SCHEDULER); a rerun computes only what the store lacks
study: $(STAMP)
	$(BIN)/python -m frictionlib.book.ch10_study

## make book: the stale derived results (make results), the study (computes only what its store lacks),
## each chapter whose stamp changed (its code cells, the code it imports, data/) re-executed in a fresh
## kernel, the HTML; make book FORCE=1: every result from scratch and every chapter re-executed
book: $(STAMP)
	$(MAKE) --no-print-directory results
	$(MAKE) --no-print-directory study
	stale="$$($(BIN)/python -m frictionlib.book.stamps stale $(if $(FORCE),--all) $(CHAPTERS))"; \
	for nb in $$stale; do $(MAKE) --no-print-directory execute NB=$$nb; done
	$(MAKE) --no-print-directory html

## make execute NB=chapters/xx.ipynb: re-execute one chapter in place (top to bottom, one kernel) and
## record its stamp in chapters/stamps.json
execute: $(STAMP)
	@echo "executing $(NB)"
	MPLBACKEND=module://matplotlib_inline.backend_inline PYTHONHASHSEED=0 \
	$(BIN)/jupyter nbconvert --to notebook --execute --inplace \
	    --ExecutePreprocessor.timeout=1200 --ExecutePreprocessor.record_timing=False --ExecutePreprocessor.kernel_name=python3 $(NB)
	$(BIN)/python -m frictionlib.book.stamps record $(NB)

## make lab: JupyterLab on the chapters; it runs from .venv, so the kernel python3 is the project's
## environment, with the same settings as make execute (the pinned floating point above, hash seed, backend)
lab: $(STAMP)
	MPLBACKEND=module://matplotlib_inline.backend_inline PYTHONHASHSEED=0 \
	$(BIN)/jupyter lab --ServerApp.root_dir=$(CURDIR) $(if $(filter 0,$(shell id -u)),--allow-root) chapters

## make mathjax: the pinned MathJax (npm registry), needs npm on the PATH
mathjax: $(MATHJAX)
$(MATHJAX):
	rm -rf _vendor/mathjax _vendor/npm && mkdir -p _vendor/npm
	cd _vendor/npm && npm pack --silent mathjax@$(MATHJAX_VERSION) > /dev/null
	echo "$(MATHJAX_SHA256)  _vendor/npm/mathjax-$(MATHJAX_VERSION).tgz" | sha256sum --check --quiet
	tar -xzf _vendor/npm/mathjax-$(MATHJAX_VERSION).tgz -C _vendor/npm
	# keep only what tex-chtml.js loads: TeX input extensions, CommonHTML fonts, menu, a11y, speech
	mkdir -p _vendor/mathjax/output
	cd _vendor/npm/package && cp -r LICENSE es5/tex-chtml.js es5/input es5/ui es5/a11y es5/sre ../../mathjax/
	cp -r _vendor/npm/package/es5/output/chtml _vendor/mathjax/output/
	rm -rf _vendor/npm
	test -s $(MATHJAX)

## make html: build the book from the stored outputs, warnings are errors
html: $(STAMP) $(MATHJAX)
	rm -rf _build
	$(BIN)/jupyter-book build . -W -n --keep-going

## make browser: open every page of the built book in headless Chromium (no network)
browser: $(STAMP)
	BOOK_HTML=$(HTML) $(BIN)/python -m pytest tests/test_browser.py -q

## make test: the book build from stored outputs (warnings are errors), unit tests with the
## browser test on that build, nbval over every chapter
test: $(STAMP)
	$(MAKE) --no-print-directory html
	BOOK_HTML=$(HTML) $(BIN)/python -m pytest tests -q
	PYTHONHASHSEED=0 $(BIN)/python -m pytest $(NBVAL) chapters -q

unit: $(STAMP)
	$(BIN)/python -m pytest tests -q --ignore=tests/test_browser.py

nbval: $(STAMP)
	PYTHONHASHSEED=0 $(BIN)/python -m pytest $(NBVAL) chapters -q

bench: $(STAMP)
	$(BIN)/python bench/bench_friction.py
	$(BIN)/python bench/bench_loop.py

clean:
	rm -rf _build _vendor
