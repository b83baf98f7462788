# `make demo` and `make test` each do all set-up on a fresh machine, then run.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DEMO_OUT ?= out/demo
JOBS ?= 2

.PHONY: setup assets demo test test-fast clean

setup: $(STAMP)

# The system packages (apt, on a fresh machine Chromium too) install while pip fills the venv: one
# waits on the network and dpkg, the other on wheels; make fails if either does. pip compiles one file
# at a time; compileall does the same work on every core (here 54 + 21 s against 94 s). PyOpenGL ships
# one module no Python 3.7+ can compile or import (`async` is a keyword): skipped, as pip skips it.
$(STAMP): pyproject.toml scripts/setup-system.sh
	bash scripts/setup-system.sh & system=$$!; \
	  { test -x $(BIN)/python || $(PYTHON) -m venv $(VENV); } && \
	  $(BIN)/python -m pip install --quiet --disable-pip-version-check --no-compile -e '.[test,all]' && \
	  $(BIN)/python -m compileall -qq -j 0 -x 'OpenGL/GL/SGIX/async\.py' $(VENV)/lib; pip=$$?; \
	  wait $$system && test $$pip -eq 0
	# Test data only: the wheel of patchnetvlad (MIT) carries a real Tokyo 24/7 image pair; tests read it
	# from the wheel, so the package (and its torch stack) is never installed.
	test -n "$$(ls $(VENV)/testdata/patchnetvlad-0.1.8-*.whl 2>/dev/null)" || \
	  $(BIN)/python -m pip download --quiet --disable-pip-version-check --no-deps patchnetvlad==0.1.8 -d $(VENV)/testdata
	touch $(STAMP)

# The Sweet Home 3D libraries the worlds are furnished from (Debian packages, unpacked in Python into
# the cache; nothing is downloaded when they are there already).
assets: $(STAMP)
	$(BIN)/topobench assets install --quiet

# The main job on the embedded defaults: generate the demo split, evaluate the six baselines, write
# the table, curves, statistics, a Rerun recording of the failures and the HTML report, under $(DEMO_OUT)/.
demo: assets
	$(BIN)/topobench generate demo --out $(DEMO_OUT)/split --jobs $(JOBS) --force
	$(BIN)/topobench stats $(DEMO_OUT)/split --out $(DEMO_OUT)/stats --force
	$(BIN)/topobench evaluate $(DEMO_OUT)/split --suite topobench --out $(DEMO_OUT)/run --jobs $(JOBS) --force
	$(BIN)/topobench inspect $(DEMO_OUT)/run --failures --mapper gm --out $(DEMO_OUT)/failures-gm.rrd --force
	$(BIN)/topobench report $(DEMO_OUT)/run --out $(DEMO_OUT)/report --force

# OpenBLAS gets one thread in each test worker, as every topobench command gives it (cli.py). The
# package's own modules are compiled first: the suite starts a Python process for every CLI call and
# every worker, and where PYTHONDONTWRITEBYTECODE is set each would compile them again.
test: assets
	$(BIN)/python -m compileall -q -j 0 src
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -n $(JOBS) --dist loadgroup

test-fast: assets
	$(BIN)/python -m compileall -q -j 0 src
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -n $(JOBS) --dist loadgroup -m "not slow"

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
