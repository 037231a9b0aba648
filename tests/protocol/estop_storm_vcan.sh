#!/usr/bin/env bash
# The e-stop under a garbage storm on vcan0 (run through tools/vcan-sandbox): `superball hil run`
# rolls the robot with six strut-fw while 2,000 random frames a second (every id but the e-stop's
# and the reserved host control's, tools/cli/hil_storm.cpp) flood the bus; after 5 s
# `superball estop --duration 1` asserts. Every board must latch it, name the host (node 10) as
# who stopped it, and still hold at the end of the run (stats JSON), the storm notwithstanding.
# RATE (default 2,000) sets the storm; 8,400 a second with the robot's frames fill 1 Mbit/s.
#   estop_storm_vcan.sh SUPERBALL [RATE]
set -euo pipefail
superball=$1 rate=${2:-2000}
# shellcheck source=tests/lib/vcan_script.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/vcan_script.sh"
fail() {
  echo "FAIL: $*" >&2
  tail -n 5 "$work"/run.err >&2 || true
  exit 1
}
field() { sed -n "s/.*\"$2\": \([a-z0-9]*\).*/\1/p" "$1"; }

"$superball" hil run --bus vcan0 --seed 1 --duration 12 --storm --storm-rate "$rate" \
  --log-dir "$work/log" --json >"$work/summary.json" 2>"$work/run.err" &
run=$!
pids+=("$run")
sleep 5
"$superball" estop --bus vcan0 --duration 1 >"$work/estop.txt" 2>&1 || fail "estop: $(cat "$work/estop.txt")"
head -n 1 "$work/estop.txt"
wait "$run" || true  # the run reports the stopped boards; what counts is each board's own stats

n=0
for s in 0 1 2 3 4 5; do
  f=$(find "$work/log" -name "strut$s.run0.json" | head -n 1)
  [ -n "$f" ] || fail "no stats from strut $s"
  latched=$(field "$f" estop_latched)
  source=$(field "$f" estop_source)
  fault=$(field "$f" fault_word)
  echo "strut $s: estop_latched $latched, estop_source $source, fault_word $fault, rx_out_of_range $(field "$f" rx_out_of_range), estop_sequence_repeats $(field "$f" estop_sequence_repeats)"
  [ "$latched" = true ] || fail "strut $s did not hold the e-stop"
  [ "$source" -eq 10 ] || fail "strut $s names source $source, not the host (10)"
  [ $((fault & 1)) -eq 1 ] || fail "strut $s: e-stop bit not in its last fault word"
  n=$((n + 1))
done
[ "$n" -eq 6 ] || fail "$n boards"
# The storm was what it says: at least 90 % of RATE over the 12 s run.
sent=$(jq '[.. | objects | .storm_sent? // empty] | max' "$work/summary.json")
[ "${sent:-0}" -ge $((rate * 12 * 9 / 10)) ] || fail "storm sent $sent frames, not $rate a second"
echo "storm: $sent frames in 12 s; bus load $(jq '[.. | objects | .bus_load? // empty] | max' \
  "$work/summary.json") of 1 Mbit/s with the robot's own frames (bits as sent)"
echo "e-stop under a $rate frames/s storm: all six latched, named the host and held to the end"
