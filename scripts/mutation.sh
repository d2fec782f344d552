#!/bin/bash
# make mutation: cosmic-ray over the core physics and second-law modules (docs/testing.md). Not part of CI.
#
# Runs in a copy of the tracked files (build/mutation/tree), so the working tree is never mutated, with one
# worker (cosmic-ray's local distributor runs one mutant at a time) at nice 10. The kernels are numba-jitted:
# NUMBA_DISABLE_JIT=1 makes the tests run the mutated Python (otherwise a cached compiled kernel, or a
# recompilation per mutant, would stand in for it). Each module runs the tests that exercise it directly,
# with pytest -x (the first failing test kills the mutant). A module has ~400-1000 mutants at ~3-15 s each, so
# by default a fixed random sample of MUTATION_SAMPLE (40) mutants per module is run (scripts/mutation_sample.py;
# MUTATION_SAMPLE=0 runs them all, for hours). Usage: scripts/mutation.sh [MODULE_NAME ...]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
PY=$ROOT/.venv/bin
WORK=${MUTATION_DIR:-$ROOT/build/mutation}
# module | tests (pytest arguments, relative to the repository root)
MODULES=(
  "sim_core/fuel_system/governor.py|tests/sim_core/fuel_system/test_governor.py"
  "sim_core/drivetrain/dyno.py|tests/sim_core/drivetrain/test_dyno.py tests/sim_core/drivetrain/test_brake_fill.py tests/sim_core/drivetrain/test_pump_dyno_loop.py"
  "sim_core/cylinder/friction.py|tests/sim_core/cylinder/test_friction.py -k 'not rated'"
  "sim_core/cylinder/heat_transfer.py|tests/sim_core/cylinder/test_heat_transfer.py"
  "sim_core/cylinder/flow.py|tests/sim_core/cylinder/test_flow.py"
  "sim_core/second_law/terms.py|tests/sim_core/second_law/test_availability.py -k 'not real and not interleaved and not plot'"
)
rm -rf "$WORK/tree"
mkdir -p "$WORK/tree"
(cd "$ROOT" && git ls-files -z | xargs -0 tar cf -) | tar xf - -C "$WORK/tree"
cd "$WORK/tree"
for spec in "${MODULES[@]}"; do
  module=${spec%%|*}
  tests=${spec#*|}
  name=$(basename "$module" .py)
  if [ $# -gt 0 ] && [[ ! " $* " =~ " $name " ]]; then continue; fi
  cat > "$WORK/$name.toml" <<TOML
[cosmic-ray]
module-path = "$module"
timeout = 300.0
excluded-modules = []
test-command = "env NUMBA_DISABLE_JIT=1 ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST $PY/python -m pytest -x -q -p no:cacheprovider $tests"

[cosmic-ray.distributor]
name = "local"
TOML
  echo "== $module"
  "$PY/cosmic-ray" baseline "$WORK/$name.toml"
  if [ ! -f "$WORK/$name.sqlite" ]; then
    "$PY/cosmic-ray" init "$WORK/$name.toml" "$WORK/$name.sqlite"
    "$PY/python" "$ROOT/scripts/mutation_sample.py" "$WORK/$name.sqlite" "${MUTATION_SAMPLE:-40}"
  fi
  nice -n 10 "$PY/cosmic-ray" exec "$WORK/$name.toml" "$WORK/$name.sqlite"
  "$PY/cr-report" "$WORK/$name.sqlite" > "$WORK/$name.report.txt"
  tail -3 "$WORK/$name.report.txt"
done
