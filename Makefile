# Every target sets up what it needs first, so a fresh clone needs only Python 3.11.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
KVENV  := .venv-kernel
KSTAMP := $(KVENV)/.installed
RSTAMP := $(VENV)/.report-browser
PSTAMP := $(VENV)/.postgres
HSTAMP := $(VENV)/.hub-proxy
# The locks every install uses (`make lock` writes them; see requirements/ and tools/lock.sh).
LOCK   := requirements/grader.lock
KLOCK  := requirements/kernel.lock
# The uv that `make lock` runs, in a venv of its own: no other target needs it.
UV_VERSION := 0.13.8
LVENV  := .venv-lock
LSTAMP := $(LVENV)/.uv-$(UV_VERSION)
# `make test-latest` runs in a copy of the checkout, with environments of its own.
LATEST_COPY := build/latest

ifeq ($(LATEST),1)
# Inside that copy: the newest releases the bounds of pyproject.toml and kernel-requirements.txt allow.
define INSTALL_GRADER
$(BIN)/python -m pip install --quiet --upgrade pip setuptools wheel
$(BIN)/python -m pip install --quiet -e '.[test,lab,cluster,service]'
endef
INSTALL_KERNEL = $(KVENV)/bin/python -m pip install --quiet -r kernel-requirements.txt
else
# The pinned versions, every file checked against its hash; then the project itself, built by
# the lock's setuptools and taking nothing more.
define INSTALL_GRADER
$(BIN)/python -m pip install --quiet --require-hashes -r $(LOCK)
$(BIN)/python -m pip install --quiet --no-build-isolation --no-deps -e .
endef
INSTALL_KERNEL = $(KVENV)/bin/python -m pip install --quiet --require-hashes -r $(KLOCK)
endif

.PHONY: help setup kernel-env test test-fast validate bench demo lab notebooks lock test-latest clean

help:
	@echo "make demo   grade the bundled sample submissions and show the results"
	@echo "make test   run every test"
	@echo "make validate  prove the course: solutions full marks, mistakes caught, data current"
	@echo "make bench-serve  jgrade serve under 300 students' hand-ins, against jgrade grade, and killed -9 three times"
	@echo "make lab    open the student notebooks in JupyterLab"
	@echo "make notebooks  refresh the notebooks' given and check cells after changing exercises/"
	@echo "make lock   pin both environments anew to the newest releases (KEEP=1: keep the pins still allowed)"
	@echo "make test-latest  the tests and validate against the newest releases, the locks untouched"

$(STAMP): pyproject.toml $(LOCK)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(INSTALL_GRADER)
	$(BIN)/python -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $(STAMP)

# The students' kernels run in an environment of their own, without this project in it.
$(KSTAMP): $(KLOCK)
	test -x $(KVENV)/bin/python || $(PYTHON) -m venv $(KVENV)
	$(INSTALL_KERNEL)
	bash tools/install-sandbox.sh
	touch $(KSTAMP)

# Headless chromium, which the class report's test looks at the page with (skipped without it).
$(RSTAMP): tools/install-report-browser.sh $(STAMP)
	bash tools/install-report-browser.sh
	touch $(RSTAMP)

# Debian's PostgreSQL, which the service's tests start a throwaway cluster of (skipped without it).
$(PSTAMP): tools/install-postgres.sh $(STAMP)
	bash tools/install-postgres.sh
	touch $(PSTAMP)

# JupyterHub's proxy (npm's configurable-http-proxy, pinned), which the Hub test starts a real Hub with (skipped without it).
$(HSTAMP): tools/install-hub-proxy.sh tools/hub-proxy/package.json tools/hub-proxy/package-lock.json $(STAMP)
	bash tools/install-hub-proxy.sh
	touch $(HSTAMP)

kernel-env: $(KSTAMP)

setup: $(STAMP) $(KSTAMP)

test: $(STAMP) $(KSTAMP) $(RSTAMP) $(PSTAMP) $(HSTAMP)
	$(BIN)/python -m pytest

test-fast: $(STAMP) $(KSTAMP) $(RSTAMP) $(PSTAMP) $(HSTAMP)
	$(BIN)/python -m pytest -m "not kernel"

validate: $(STAMP) $(KSTAMP)
	$(BIN)/jgrade validate

bench: $(STAMP) $(KSTAMP)
	$(BIN)/jgrade bench

# jgrade serve under a class's load over loopback, against jgrade grade on the same class, then
# killed with SIGKILL three times during such a load of 100 students (grader/service/loadbench.py; an estimate,
# not yet measured: ~25 min on an idle 2-core machine, far longer on a busy one).
.PHONY: bench-serve
bench-serve: $(STAMP) $(KSTAMP)
	$(BIN)/python -m grader.service.loadbench --students 300 --fault-students 100 --out build/bench-serve.json

demo: $(STAMP) $(KSTAMP)
	$(BIN)/python -m grader demo

lab: $(STAMP)
	$(BIN)/jgrade release --out build/student
	cd build/student && ../../$(BIN)/jupyter lab $(if $(filter 0,$(shell id -u)),--allow-root,)

notebooks: $(STAMP)
	$(BIN)/python -c "from grader.course.release import refresh_in_place; refresh_in_place()"

# Pins anew: the newest releases the bounds allow, for Python 3.11 on Linux, with hashes. A
# changed lock makes the next target reinstall; run `make test-latest` first to see what changes.
$(LSTAMP):
	rm -rf $(LVENV)
	$(PYTHON) -m venv $(LVENV)
	$(LVENV)/bin/python -m pip install --quiet uv==$(UV_VERSION)
	touch $(LSTAMP)

lock: $(LSTAMP)
	UV=$(LVENV)/bin/uv bash tools/lock.sh $(if $(KEEP),--keep,)

# The suite and `jgrade validate` on the newest releases, in a copy of this checkout (its files as
# they are now, committed or not) whose .venv and .venv-kernel take no lock: an upgrade is then a
# decision, made with `make lock` once this passes. The locks and this checkout's venvs are untouched.
test-latest:
	rm -rf $(LATEST_COPY)
	mkdir -p $(LATEST_COPY)
	git ls-files -z --cached --others --exclude-standard | tar --null -T - -cf - | tar -xf - -C $(LATEST_COPY)
	$(MAKE) -C $(LATEST_COPY) LATEST=1 setup
	@$(LATEST_COPY)/.venv/bin/python tools/lock_drift.py $(LOCK) $(LATEST_COPY)/.venv $(KLOCK) $(LATEST_COPY)/.venv-kernel
	$(MAKE) -C $(LATEST_COPY) LATEST=1 test validate

clean:
	rm -rf $(VENV) $(KVENV) $(LVENV) build demo-output .pytest_cache
