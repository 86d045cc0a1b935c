# Every target sets up what it needs first, so a fresh clone needs only Python 3.11.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
KVENV  := .venv-kernel
KSTAMP := $(KVENV)/.installed
RSTAMP := $(VENV)/.report-browser

.PHONY: help setup kernel-env test test-fast validate bench demo lab notebooks clean

help:
	@echo "make demo   grade the bundled sample submissions and show the results"
	@echo "make test   run every test"
	@echo "make validate  prove the course: solutions full marks, mistakes caught, data current"
	@echo "make lab    open the student notebooks in JupyterLab"
	@echo "make notebooks  refresh the notebooks' given and check cells after changing exercises/"

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,lab]'
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# The students' kernels run in an environment of their own, without this project in it.
$(KSTAMP): kernel-requirements.txt
	test -x $(KVENV)/bin/python || $(PYTHON) -m venv $(KVENV)
	$(KVENV)/bin/python -m pip install --quiet -r kernel-requirements.txt
	bash tools/install-sandbox.sh
	touch $(KSTAMP)

# Headless chromium, which the class report's test looks at the page with (skipped without it).
$(RSTAMP): tools/install-report-browser.sh $(STAMP)
	bash tools/install-report-browser.sh
	touch $(RSTAMP)

kernel-env: $(KSTAMP)

setup: $(STAMP) $(KSTAMP)

test: $(STAMP) $(KSTAMP) $(RSTAMP)
	$(BIN)/python -m pytest

test-fast: $(STAMP) $(KSTAMP) $(RSTAMP)
	$(BIN)/python -m pytest -m "not kernel"

validate: $(STAMP) $(KSTAMP)
	$(BIN)/jgrade validate

bench: $(STAMP) $(KSTAMP)
	$(BIN)/jgrade bench

demo: $(STAMP) $(KSTAMP)
	$(BIN)/python -m grader demo

lab: $(STAMP)
	$(BIN)/jgrade release --out build/student
	cd build/student && ../../$(BIN)/jupyter lab $(if $(filter 0,$(shell id -u)),--allow-root,)

notebooks: $(STAMP)
	$(BIN)/python -c "from grader.course.release import refresh_in_place; refresh_in_place()"

clean:
	rm -rf $(VENV) $(KVENV) build demo-output .pytest_cache
