# The two commands of the README:  make demo  (the virtual dyno test)  and  make test  (all tests).
# Both bootstrap what they need: .venv with the pinned wheels, the project (editable), the interfaces.
# Stamps make a second run skip every set-up step whose inputs did not change.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
DEPS_STAMP := $(VENV)/.stamp-deps
MSGS_STAMP := $(VENV)/.stamp-msgs
MSG_SOURCES := $(shell find msgs -type f 2>/dev/null) scripts/build_msgs.sh

.PHONY: setup demo test bench mutation clean

setup: $(MSGS_STAMP)

$(DEPS_STAMP): requirements.lock pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	@$(PY) -m pip install -q --disable-pip-version-check --upgrade pip
	@echo "installing pinned Python packages into $(VENV) ..."
	@$(PY) -m pip install -q --disable-pip-version-check -r requirements.lock
	@$(PY) -m pip install -q --disable-pip-version-check --no-deps -e .
	@touch $@

$(MSGS_STAMP): $(DEPS_STAMP) $(MSG_SOURCES)
	@echo "building msgs/bench_msgs ..."
	@scripts/build_msgs.sh
	@touch $@

demo: setup
	$(PY) -m bench demo

test: setup
	$(PY) -m pytest -q

bench: setup
	$(PY) benchmarks/run_all.py

# mutation testing of the core physics and second-law modules (cosmic-ray, one worker; not in CI; long:
# see docs/testing.md). Results in build/mutation/<module>.report.txt; a second run resumes where it stopped.
mutation: setup
	scripts/mutation.sh

clean:
	rm -rf build $(VENV)
