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

# uv installs environment.txt: on this 2-core machine 73 s with nothing cached, where pip took 197 s
# (183 s of CPU, with its cache full). Both byte-compile every module at install (uv on every core):
# where PYTHONDONTWRITEBYTECODE is set, as on this machine, nothing is compiled later, and without it
# each process would compile torch, scipy and the rest again (the suite took 8 min longer). uv does not
# read pip's settings, so the machine's wheel folders (pip's find-links, where the CPU build of torch
# may lie) are passed on; asked of pip only when a recipe installs (=, not :=).
UV_VERSION  := 0.13.15
FIND_LINKS   = $(or $(PIP_FIND_LINKS),$(shell $(PYTHON) -m pip config get global.find-links 2>/dev/null))
UV_INSTALL   = $(VENV)/bin/uv pip install --quiet --compile-bytecode --python $(PY) \
               $(foreach d,$(FIND_LINKS),--find-links $(d))

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet uv==$(UV_VERSION)
	$(UV_INSTALL) -r environment.txt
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
	$(UV_INSTALL) -r environment-lab.txt
	touch $(LAB)

lab: $(LAB)
	$(VENV)/bin/jupyter lab notebooks/

unit: venv
	$(PY) -m pytest -n 2 -m "not notebooks and not slow"

clean-build:
	rm -rf build
