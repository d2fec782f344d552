# The two commands of the README:  make demo  (the virtual dyno test)  and  make test  (all tests).
# Both bootstrap what they need: .venv with the pinned wheels, the project (editable), the interfaces.
# Stamps make a second run skip every set-up step whose inputs did not change.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
DEPS_STAMP := $(VENV)/.stamp-deps
MSGS_STAMP := $(VENV)/.stamp-msgs
MSG_SOURCES := $(shell find msgs -type f 2>/dev/null) scripts/build_msgs.sh
AMENT_STAMP := $(VENV)/.stamp-ament
# What scripts/register_ament.py writes into the venv's ament index depends on these. The launch files are
# linked, so only adding or removing one matters: LAUNCH_LIST records their names and is rewritten (while
# make reads this file) only when that set changed; a __pycache__ that launch leaves there is no change.
LAUNCH_FILES := $(sort $(notdir $(filter-out %/__pycache__,$(wildcard ros_pkgs/bench_bringup/launch/*))))
LAUNCH_LIST := $(VENV)/.launch-files
ifneq ($(wildcard $(VENV)/bin/python),)
ifneq ($(LAUNCH_FILES),$(strip $(file < $(LAUNCH_LIST))))
$(file > $(LAUNCH_LIST),$(LAUNCH_FILES))
endif
endif
AMENT_SOURCES := $(wildcard ros_pkgs/*/package.xml) $(wildcard ros_pkgs/*/*/executables.py) \
                 $(LAUNCH_LIST) scripts/register_ament.py

.PHONY: setup demo test bench env mutation soak-rss clean

setup: $(MSGS_STAMP) $(AMENT_STAMP)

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

# the ROS packages of ros_pkgs/ in the venv's ament index (ros2 pkg / run / launch find them)
$(AMENT_STAMP): $(DEPS_STAMP) $(AMENT_SOURCES)
	@$(PY) scripts/register_ament.py
	@touch $@

$(LAUNCH_LIST): | $(DEPS_STAMP)
	@echo '$(LAUNCH_FILES)' > $@

# how to use upstream ROS 2 tools with this venv
env: setup
	@echo "In bash:  source $(CURDIR)/setup.bash"
	@echo "  exports AMENT_PREFIX_PATH (the venv: bench_wire, bench_nodes, bench_bringup, bench_msgs and the ROS"
	@echo "  wheels), LD_LIBRARY_PATH (the venv's lib/ and the wheels' ros_*.libs), PATH (.venv/bin) and"
	@echo "  ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless set; then e.g.  ros2 run bench_nodes cylinder --ros-args -p index:=3"
	@echo "  (the ros2 CLI and launch are not wheels: build them from source into another venv: docs/ros_packages.md)"

demo: setup
	$(PY) -m bench demo

test: setup
	$(PY) -m pytest -q

bench: setup
	$(PY) benchmarks/run_all.py

# a long graph run (bench up --cycles SOAK_CYCLES, default 2000): every node's RSS after warm-up and at the end
# (growth < 5 %) and the recorder's lag over the run (docs/reliability.md); not in CI; long
SOAK_CYCLES ?= 2000
soak-rss: setup
	$(PY) scripts/soak_rss.py --cycles $(SOAK_CYCLES)

# mutation testing of the core physics and second-law modules (cosmic-ray, one worker; not in CI; long:
# see docs/testing.md). Results in build/mutation/<module>.report.txt; a second run resumes where it stopped.
mutation: setup
	scripts/mutation.sh

clean:
	rm -rf build $(VENV)
