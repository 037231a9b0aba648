#!/usr/bin/env bash
# pool_query under a flood on vcan0 (run through tools/vcan-sandbox): `superball hil run` rolls the
# robot for 12 s with six strut-fw whose two store slots each hold a pool signed by the build's test
# key (what a query is answered about), while cangen sends RATE pool_query frames a second to all
# six boards from 2 s on (0: none, the baseline). With a flood every board must refuse and count the
# queries beyond its rate (pool_query_rate_refused, rx_checks.hpp) and run to the end; each
# board's max_late_us and missed deadlines are printed (docs/RESULTS.md), not judged: they are
# the machine's as much as the firmware's.
#   pool_query_flood_vcan.sh SUPERBALL TEST_KEY_DIR POOL_JSON [RATE_PER_S]
set -euo pipefail
superball=$1 test_key=$2 pool=$3 rate=${4:-2000}
# shellcheck source=tests/lib/vcan_script.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/vcan_script.sh"
fail() {
  echo "FAIL: $*" >&2
  tail -n 5 "$work"/run.err >&2 || true
  exit 1
}
field() { sed -n "s/.*\"$2\": \([a-z0-9]*\).*/\1/p" "$1"; }
[[ "$rate" =~ ^[0-9]+$ ]] || fail "RATE_PER_S must be a whole number of frames a second, got '$rate'"
command -v cangen >/dev/null || fail "cangen (can-utils) is not installed"

# Both slots hold a signed record (nothing active: the boards roll on their built-in pool), so a
# query is about two pools whose checks include a signature each.
# (pool sign writes the signature into the file it signs: a copy.)
cp "$pool" "$work/pool.json"
"$superball" pool sign "$work/pool.json" --key "$test_key" --record "$work/record.bin" >/dev/null
for s in 0 1 2 3 4 5; do
  mkdir -p "$work/store/strut$s"
  cp "$work/record.bin" "$work/store/strut$s/slot0.bin"
  cp "$work/record.bin" "$work/store/strut$s/slot1.bin"
done

"$superball" hil run --bus vcan0 --seed 1 --duration 12 --store "$work/store" \
  --log-dir "$work/log" --json >"$work/summary.json" 2>"$work/run.err" &
run=$!
pids+=("$run")
flood_s=8
if [ "$rate" -gt 0 ]; then
  sleep 2
  # pool_query from host session 0 (id 0x3C0, docs/protocol.md), targets 0x3F: every board.
  gap_ms="$(awk -v r="$rate" 'BEGIN { printf "%.3f", 1000 / r }')"
  timeout "$flood_s" cangen vcan0 -I 3C0 -L 1 -D 3F -g "$gap_ms" -i >/dev/null 2>&1 || true
fi
wait "$run" || fail "hil run failed"

n=0
for s in 0 1 2 3 4 5; do
  f=$(find "$work/log" -name "strut$s.run0.json" | head -n 1)
  [ -n "$f" ] || fail "no stats from strut $s"
  refused=$(field "$f" pool_query_rate_refused)
  echo "strut $s: max_late_us $(field "$f" max_late_us), missed_deadlines $(field "$f" missed_deadlines), cycles $(field "$f" cycles), pool_query_rate_refused $refused"
  if [ "$rate" -gt 0 ]; then
    [ "${refused:-0}" -gt 0 ] || fail "strut $s refused no pool_query of a $rate frames/s flood"
  else
    [ "${refused:-0}" -eq 0 ] || fail "strut $s refused $refused pool_query frames without a flood"
  fi
  n=$((n + 1))
done
[ "$n" -eq 6 ] || fail "$n boards"
echo "pool_query at $rate frames/s for ${flood_s} s during a 12 s hil run: six boards ran to the end"
