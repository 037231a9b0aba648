#!/usr/bin/env bash
# HIL smoke test of strut-fw on vcan0 (run through tools/vcan-sandbox): one board, drive feedback
# and endcap readings injected with cansend, the bus captured with candump -L and decoded through
# docs/superball.dbc. Then SIGTERM must stop a board cleanly with its stats written.
#   hil_strut_fw_smoke.sh STRUT_FW PROTOCOL_GEN DBC
set -euo pipefail
strut_fw=$1 gen=$2 dbc=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# Strut 2's drives report 0.8 m on every muscle and its endcaps "lo in contact, both valid", every
# 10 ms for 1.5 s, replayed by one canplayer process (a process per frame is slow in the sandbox).
for i in $(seq 0 149); do
  printf '(%d.%06d) vcan0 282#401F401F401F401F\n(%d.%06d) vcan0 182#0D00\n' \
    $((i / 100)) $((i % 100 * 10000)) $((i / 100)) $((i % 100 * 10000 + 100))
done >"$work/feed.log"

candump -L vcan0 >"$work/bus.log" &
dump=$!
"$strut_fw" --bus vcan0 --strut 2 --duration 2 --stats-json "$work/stats.json" &
fw=$!
sleep 0.2
canplayer -I "$work/feed.log"
wait "$fw" || fail "strut-fw exited with $?"
sleep 0.1
kill "$dump"
wait "$dump" 2>/dev/null || true
cat "$work/stats.json"

num() { sed -n "s/.*\"$1\": \([0-9]*\).*/\1/p" "$work/stats.json"; }
# The schedule is a fixed 10 ms grid: cycles run plus cycles skipped after a late start cover the
# 2 s, however loaded the machine is; a burst of catch-up cycles would show as more.
covered=$(($(num cycles) + $(num skipped_cycles)))
[ "$covered" -ge 195 ] && [ "$covered" -le 205 ] || fail "$covered periods covered in 2 s"
[ "$(num cycles)" -ge 50 ] || fail "only $(num cycles) cycles in 2 s"
[ "$(num setpoints_sent)" -ge 1 ] || fail "no setpoint frame sent"
[ "$(num drive_feedback_frames)" -ge 1 ] || fail "no drive feedback received"
[ "$(num endcap_frames)" -ge 1 ] || fail "no endcap frame received"
[ "$(num tx_frames)" -ge "$(num cycles)" ] || fail "fewer frames sent than cycles"

"$gen" decode --dbc "$dbc" --known "$work/bus.log" >"$work/decoded.txt"
grep -q "STRUT_STATUS_STRUT2 contact_lo=1 contact_hi=0 contact_valid=1" "$work/decoded.txt" ||
  fail "no status frame with the injected contacts: $(grep STRUT_STATUS "$work/decoded.txt" | tail -n 1)"
grep -q "MUSCLE_SETPOINT_STRUT2 rest_length_0=0.8 m" "$work/decoded.txt" ||
  fail "no setpoint holding the reported 0.8 m: $(grep SETPOINT "$work/decoded.txt" | tail -n 1)"

"$strut_fw" --bus vcan0 --strut 4 --stats-json "$work/term.json" &
fw=$!
sleep 0.5
kill -TERM "$fw"
rc=0
wait "$fw" || rc=$?
[ "$rc" -eq 0 ] || fail "strut-fw exited with $rc after SIGTERM"
grep -q '"exit_signal": 15' "$work/term.json" || fail "stats after SIGTERM: $(cat "$work/term.json")"
echo "hil strut-fw smoke: ok"
