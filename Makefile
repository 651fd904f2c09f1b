# Two entry points for a fresh machine with python3 and make:
#   make reproduce   set up .venv, then regenerate every notebook at the papers' budgets
#   make test        set up .venv, then run the whole test suite (incl. quick notebook runs)
#   make lab         set up .venv and JupyterLab (environment-lab.txt), then open the notebooks in it
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
LAB    := $(VENV)/.lab-installed

.PHONY: venv reproduce quick test unit lab clean-build

venv: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r environment.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	TMPDIR=$(abspath $(VENV)) $(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null  # its scratch folder stays in .venv
	touch $(STAMP)

reproduce: venv
	$(PY) -m peginhole reproduce

quick: venv
	$(PY) -m peginhole reproduce --quick

test: venv
	$(PY) -m pytest -n 2 --dist loadgroup

$(LAB): $(STAMP) environment-lab.txt
	$(PY) -m pip install --quiet -r environment-lab.txt
	touch $(LAB)

lab: $(LAB)
	$(VENV)/bin/jupyter lab notebooks/

unit: venv
	$(PY) -m pytest -n 2 -m "not notebooks and not slow"

clean-build:
	rm -rf build
