#!/usr/bin/env bash
# Soak tests of the bench's reliability (issue 13; docs/reliability.md). Not in CI: about 2-4 hours on 2 cores.
#   1. the 600-cycle load-ramp run with two CPU hogs loading both cores, LOADED_RUNS times (default 3)
#   2. the loaded-machine stress test (test_bag_determinism.py -k same_config_records_the_same_bag), STRESS_RUNS
#      times (default 5)
#   3. tests/bench_bringup/test_bench_graph.py and test_bag_determinism.py, LOOPS times each (default 20), in turn
# Every run is counted, pass or fail; nothing is rerun. The summary goes to stdout and to $OUT/summary.txt.
# Usage: scripts/soak_tests.sh [OUT_DIR]   (env: LOADED_RUNS, STRESS_RUNS, LOOPS, CYCLES)
set -u
cd "$(dirname "$0")/.."
PY=.venv/bin/python
OUT=${1:-/tmp/bench_soak_$(date +%Y%m%d_%H%M%S)}
LOADED_RUNS=${LOADED_RUNS:-3}
STRESS_RUNS=${STRESS_RUNS:-5}
LOOPS=${LOOPS:-20}
CYCLES=${CYCLES:-600}
mkdir -p "$OUT"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-88}
summary() { echo "$*" | tee -a "$OUT/summary.txt"; }

hogs=()
start_hogs() { for _ in 1 2; do $PY -c "while True: pass" & hogs+=($!); done; }
stop_hogs() { for pid in "${hogs[@]}"; do kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; done; hogs=(); }
trap stop_hogs EXIT

ok=0
for i in $(seq 1 "$LOADED_RUNS"); do
  start_hogs
  t0=$(date +%s)
  if $PY -m bench up config/scenarios/load_ramp.yaml --cycles "$CYCLES" --out "$OUT/loaded_$i" -q \
       > "$OUT/loaded_$i.log" 2>&1; then ok=$((ok + 1)); r=ok; else r="FAILED ($(grep -m1 'first node to fail' "$OUT/loaded_$i.log"))"; fi
  stop_hogs
  summary "loaded $CYCLES-cycle load_ramp run $i/$LOADED_RUNS: $r in $(( $(date +%s) - t0 )) s"
done
summary "loaded $CYCLES-cycle runs: $ok of $LOADED_RUNS completed"

declare -A passed
run_once() {  # run_once NAME I PYTEST_ARGS...: one counted run, its log in $OUT/NAME_I.log
  local name=$1 i=$2
  shift 2
  if $PY -m pytest -q -p no:cacheprovider "$@" > "$OUT/${name}_$i.log" 2>&1; then
    passed[$name]=$(( ${passed[$name]:-0} + 1 )); summary "  $name run $i: passed";
  else summary "  $name run $i failed: $(grep -m1 -E '^(FAILED|ERROR)' "$OUT/${name}_$i.log")"; fi
}
for i in $(seq 1 "$STRESS_RUNS"); do
  run_once stress "$i" tests/bench_bringup/test_bag_determinism.py -k same_config_records_the_same_bag
done
[ "$STRESS_RUNS" -gt 0 ] && summary "stress: ${passed[stress]:-0} of $STRESS_RUNS passed"
# the two module loops alternate, so that a soak cut short still has a count of each
for i in $(seq 1 "$LOOPS"); do
  run_once bench_graph "$i" tests/bench_bringup/test_bench_graph.py
  run_once bag_determinism "$i" tests/bench_bringup/test_bag_determinism.py
done
summary "bench_graph: ${passed[bench_graph]:-0} of $LOOPS passed"
summary "bag_determinism: ${passed[bag_determinism]:-0} of $LOOPS passed"
echo "logs and summary: $OUT"
