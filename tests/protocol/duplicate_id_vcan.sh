#!/usr/bin/env bash
# A second node claiming strut 3's id on vcan0 (run through tools/vcan-sandbox; docs/ARCHITECTURE.md,
# "Receive discipline"): the virtual robot (`hil serve`) and six strut-fw processes roll; a seventh
# strut-fw started with --strut 3 runs next to them for 3 s. Each of the two strut-3 boards hears
# the other's status frames with its own id: both count them (stats JSON duplicate_id_frames),
# flag it (duplicate_id) and log it (their heartbeats say "duplicate id" meanwhile), and the
# other five count none.
#   duplicate_id_vcan.sh STRUT_FW SUPERBALL
set -euo pipefail
strut_fw=$1 superball=$2
# shellcheck source=tests/lib/vcan_script.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/vcan_script.sh"
fail() {
  echo "FAIL: $*" >&2
  tail -n 5 "$work"/*.err >&2 || true
  exit 1
}
# count FILE KEY: a number from a stats JSON object.
count() { sed -n "s/.*\"$2\": \([0-9]*\).*/\1/p" "$1"; }
flag() { sed -n "s/.*\"$2\": \([a-z]*\).*/\1/p" "$1"; }

"$superball" hil serve --bus vcan0 --duration 20 --wait-boards 10 --quiet >"$work/serve.out" \
  2>"$work/serve.err" &
pids+=($!)
boards=()
for s in 0 1 2 3 4 5; do
  "$strut_fw" --bus vcan0 --strut "$s" --duration 9 --stats-json "$work/stats$s.json" \
    2>>"$work/fw$s.err" &
  boards+=($!)
  pids+=($!)
done
sleep 4
"$strut_fw" --bus vcan0 --strut 3 --duration 3 --stats-json "$work/rogue.json" 2>"$work/rogue.err" ||
  fail "the second strut 3: exit $?"
for p in "${boards[@]}"; do wait "$p" || fail "a board exited $?"; done

rogue=$(count "$work/rogue.json" duplicate_id_frames)
real=$(count "$work/stats3.json" duplicate_id_frames)
echo "second strut 3 (3 s): heard $rogue status frames with its id, duplicate_id $(flag "$work/rogue.json" duplicate_id)"
echo "strut 3: heard $real status frames with its id from the second one"
[ "${rogue:-0}" -ge 100 ] || fail "the second strut 3 counted ${rogue:-none} (3 s of a 100 Hz board)"
[ "${real:-0}" -ge 100 ] || fail "strut 3 counted ${real:-none}"
[ "$(flag "$work/rogue.json" duplicate_id)" = true ] || fail "the second strut 3 does not flag it"
# Each says so in its log, the first board also that it stopped.
grep -q "another node sends status frames with this strut id" "$work/rogue.err" ||
  fail "the second strut 3 did not log it"
grep -q "another node sends status frames with this strut id" "$work/fw3.err" ||
  fail "strut 3 did not log it"
grep -q "no status frames with this strut id from another node any more" "$work/fw3.err" ||
  fail "strut 3 did not log the end of it"
for s in 0 1 2 4 5; do
  n=$(count "$work/stats$s.json" duplicate_id_frames)
  [ "${n:-x}" -eq 0 ] || fail "strut $s counted $n duplicate-id frames"
  j=$(count "$work/stats$s.json" status_sequence_jumps)
  echo "strut $s: status sequence jumps $j, repeats $(count "$work/stats$s.json" status_sequence_repeats), behind $(count "$work/stats$s.json" status_sequence_behind)"
done
echo "a second node with strut 3's id: both strut-3 boards count and flag it, the others do not"
