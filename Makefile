PYTHON ?= python

.PHONY: install test test-slow bench

install:
	$(PYTHON) -m pip install torch==2.13.0
	$(PYTHON) -m pip install -e ".[test]"

test:  ## on every CPU (pytest-xdist); one test file: python -m pytest tests/test_x.py
	$(PYTHON) -m pytest -q -n auto

test-slow:
	$(PYTHON) -m pytest -q -m slow

bench:  ## make bench [ONLY="large sheets"]: those parts only, the rest kept
	$(PYTHON) -m pip install -q potracer
	$(PYTHON) -m benchmarks.run $(if $(ONLY),--only $(ONLY))
