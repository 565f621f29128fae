# One command sets up and runs each job: the virtual environment is created (or refreshed
# when pyproject.toml changes) by the `$(VENV)/.installed` prerequisite.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
OUT    ?= out

.PHONY: demo test bench fuzz clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

demo: $(VENV)/.installed
	$(BIN)/python -m bndsl.cli.demo --out $(OUT)

test: $(VENV)/.installed
	$(BIN)/python -m pytest

FUZZ_SECONDS ?= 600

# The fuzz test of `make test`, with fresh random cases for FUZZ_SECONDS seconds.
fuzz: $(VENV)/.installed
	FUZZ_SECONDS=$(FUZZ_SECONDS) $(BIN)/python -m pytest tests/test_fuzz.py -q -s -p no:cacheprovider

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info .pytest_cache .hypothesis
