# afpform developer entry points. `make run` and `make test` are all a newcomer needs.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
DECK    ?= decks/examples/cantilever_plate.yaml
OUT     ?= results/example
# test workers (pytest-xdist): one per core; each runs its kernels on one thread (tests/conftest.py)
TEST_JOBS ?= auto

.PHONY: install run test regress references bench lint clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(BIN)/afpform run $(DECK) --out $(OUT)
	@echo "Results: $(OUT)/results.h5 (histories) and $(OUT)/*.pvd (open in ParaView)"

test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadfile

regress: $(STAMP)
	$(BIN)/python -m pytest -q -m regress

# rewrite tests/reference/*.h5 (the short variants' histories) after a deliberate change;
# the full decks' references: AFPFORM_UPDATE_REFERENCES=1 make regress
references: $(STAMP)
	AFPFORM_UPDATE_REFERENCES=1 $(BIN)/python -m pytest -q -m "regress or not regress" \
	  tests/verification/test_characterization.py tests/regress/test_validation_short.py -k "deck or short"

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_shell.py
	$(BIN)/python benchmarks/bench_contact.py
	$(BIN)/python benchmarks/bench_forming.py

lint: $(STAMP)
	$(BIN)/ruff check afpform tests benchmarks

clean:
	rm -rf $(VENV) results .pytest_cache
