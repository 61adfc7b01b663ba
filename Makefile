# The workbook's commands.  Two are all a reader needs:
#   make book   – the rendered HTML book in _build/html (from the stored notebook outputs)
#   make test   – the whole test suite (unit tests, nbval, regeneration checks, strict book build)
# Both create or reuse the virtual environment .venv from environment.txt.

PYTHON ?= python3.11
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# The installer of environment.txt's pins: uv, the same packages as pip in about a quarter of the
# time (45 s against 220 s for a fresh .venv here); bytecode compiled at install, as pip does.
UV     := uv==0.13.8

.PHONY: book pdf test unit nbval lint regen wheel strict-book render-check explorer e2e sliders notebooks figure-text dashboard benchmarks lab clean env

env: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11) or sys.version_info < (3, 11, 5))' || \
	  { echo "make: $(PYTHON) is $$($(PYTHON) --version 2>&1); environment.txt needs CPython 3.11 >= 3.11.5 (set PYTHON=...)"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check $(UV)
	$(VENV)/bin/uv pip install --quiet --python $(PY) --compile-bytecode -r environment.txt
	$(VENV)/bin/uv pip install --quiet --python $(PY) --no-deps --no-build-isolation -e .
	touch $(STAMP)

book: $(STAMP)
	$(VENV)/bin/jupyter-book build . --builder html -W --keep-going
	@echo "book: $(CURDIR)/_build/html/index.html"

# The printable edition: the whole book as one PDF (A4, numbered chapters, typeset math, page
# numbers), offline: jupyter-book's single-page HTML build (reusing the HTML build's environment),
# printed by Debian's Chromium (tools/browser/print-pdf.mjs; the interactive elements keep their
# default frame, _static/gspnav-print.css), then checked: every chapter of _toc.yml with a page of
# its own (tools/check_pdf.py).  All three in tools/make_pdf.py, which `make test` runs as its check
# `pdf`.  The build goes under $(PDF_BUILD)/_build: singlehtml/ and pdf/gspnav-workbook.pdf.
PDF_BUILD ?= .
pdf: $(STAMP)
	$(PY) tools/make_pdf.py --build $(PDF_BUILD)

test: $(STAMP)
	$(PY) tools/run_tests.py

# The steps of `make test`, one by one
unit: $(STAMP)
	$(PY) tools/run_tests.py unit
nbval: $(STAMP)
	$(PY) tools/run_tests.py nbval
lint: $(STAMP)
	$(PY) tools/run_tests.py lint
regen: $(STAMP)
	$(PY) tools/run_tests.py regen
wheel: $(STAMP)
	$(PY) tools/run_tests.py wheel
strict-book: $(STAMP)
	$(PY) tools/run_tests.py book
render-check: $(STAMP)
	$(PY) tools/run_tests.py render
explorer: $(STAMP)
	$(PY) tools/run_tests.py explorer
e2e: $(STAMP)
	$(PY) tools/run_tests.py e2e
sliders: $(STAMP)
	$(PY) tools/run_tests.py sliders

# Re-execute every chapter notebook in place (after a change in the package)
notebooks: $(STAMP)
	$(PY) tools/execute_notebooks.py

# The figure registry's record of each figure's smallest text, which the render check reads
# (data/figures/text_sizes.json; the unit tests compare it with the registry's figures)
figure-text: $(STAMP)
	$(PY) tools/record_figure_text.py

benchmarks: $(STAMP)
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

# The dashboard chapter as a standalone page (Voilà, 127.0.0.1 only), with a random token: open the
# URL it prints, http://127.0.0.1:8866/?token=... (as JupyterLab does; JUPYTER_TOKEN sets the token).
# Without the token a request gets the login page, no kernel: another user of this machine cannot
# open the page or run its kernel.
dashboard: $(STAMP)
	JUPYTER_PATH=tools/jupyter $(VENV)/bin/voila --no-browser --Voila.ip=127.0.0.1 --port=8866 --token --template=gspnav notebooks/dashboard.ipynb

# JupyterLab on 127.0.0.1, with its token (printed in the URL at start), opened on notebooks/.
# --allow-root always: jupyter_server refuses to start when the effective uid is 0 (containers and
# CI machines run as root) unless it is given, and for any other uid the flag changes nothing (it
# only skips that one check), so one command line serves both.  The protection stays what it
# is: bound to 127.0.0.1, and every request needs the token.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab --ip=127.0.0.1 --no-browser --allow-root notebooks/

clean:
	rm -rf _build .pytest_cache
