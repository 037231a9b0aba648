#!/usr/bin/env bash
# The e-stop semantics on vcan0 (run through tools/vcan-sandbox; docs/ARCHITECTURE.md, "E-stop
# semantics"), with the virtual robot (`hil serve`) and six strut-fw processes:
#   - e-stop while rolling (`superball estop --duration 1`): all six hold after the source ends;
#   - strut 2 SIGKILLed and restarted: it boots held (heartbeat estop_source 254) and all six hold;
#   - a signed clear while `superball estop` asserts: refused "estop_asserted" by all six, logged;
#   - a clear by a key the boards do not trust, and the recorded clear replayed: refused;
#   - the source stopped, the signed clear: all six carried out, and the robot rolls again.
#   estop_vcan.sh STRUT_FW SUPERBALL TEST_KEY_DIR
set -euo pipefail
strut_fw=$1 superball=$2 test_key=$3
# shellcheck source=tests/lib/vcan_script.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/vcan_script.sh"
# shellcheck source=tests/lib/board_frames.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/board_frames.sh"
fail() {
  echo "FAIL: $*" >&2
  tail -n 5 "$work"/fw*.err >&2 || true
  exit 1
}

start() {  # start STRUT...
  for s in "$@"; do
    "$strut_fw" --bus vcan0 --strut "$s" --duration 90 --stats-json "$work/stats$s.json" \
      2>>"$work/fw$s.err" &
    pids[s]=$!
  done
}
# setpoints SECONDS: the muscle_setpoint frames (0x200..0x205) of that long, one "id payload" a line.
setpoints() {
  timeout "$1" candump -L vcan0,200:7F8 | awk '{print $3}' | tr '#' ' ' >"$work/sp.txt" || true
}
# boards_changing: how many boards' setpoints changed in the last capture; boards_seen: sent any.
boards_changing() { sort -u "$work/sp.txt" | awk '{n[$1]++} END {c = 0; for (i in n) if (n[i] > 1) c++; print c}'; }
boards_seen() { awk '{print $1}' "$work/sp.txt" | sort -u | wc -l; }
expect_all_held() {  # expect_all_held WHAT
  setpoints 1
  [ "$(boards_seen)" -eq 6 ] || fail "$1: setpoints from $(boards_seen) boards"
  [ "$(boards_changing)" -eq 0 ] || fail "$1: $(boards_changing) boards still move their muscles"
}
# estop_source S: byte 5 of strut S's next heartbeat (sent once a second).
estop_source() {
  local line
  line=$(timeout 3 candump -L -n 1 "vcan0,30$1:7FF") || fail "no heartbeat from strut $1"
  local data=${line##*#}
  echo "$((16#${data:10:2}))"
}

sb keys generate "$work/rogue" >/dev/null
"$superball" hil serve --bus vcan0 --duration 80 --wait-boards 10 --quiet >"$work/serve.out" \
  2>"$work/serve.err" &
bg+=($!)
start 0 1 2 3 4 5
sleep 4

# --- rolling --------------------------------------------------------------------------------------
setpoints 2
[ "$(boards_changing)" -ge 1 ] || fail "not rolling before the e-stop"
echo "rolling: $(boards_changing) boards moved their muscles in 2 s"

# --- e-stop while rolling: a source that asserts 1 s and ends -------------------------------------
sb estop --bus vcan0 --duration 1 >"$work/estop1.txt" 2>&1 || fail "estop: $(cat "$work/estop1.txt")"
sent=$(sed -n 's/^estop: sent \([0-9]*\) frames.*/\1/p' "$work/estop1.txt")
[ "${sent:-0}" -ge 9 ] && [ "$sent" -le 12 ] || fail "1 s at 100 ms: $sent frames"
sleep 0.4  # past the assert timeout: nobody asserts any more
expect_all_held "after the e-stop ended"
for s in 0 1 2 3 4 5; do
  [ $(( $(fault_word "$s") & 1 )) -eq 1 ] || fail "strut $s: e-stop bit not set"
done
[ "$(estop_source 0)" -eq 10 ] || fail "strut 0 names source $(estop_source 0), not the host (10)"
echo "e-stop while rolling: $sent frames in 1 s; six boards latched and hold, source node 10"

# --- strut 2 SIGKILLed and restarted: it boots held ----------------------------------------------
kill -9 "${pids[2]}"
wait "${pids[2]}" 2>/dev/null || true
sleep 0.3
start 2
sleep 0.5
expect_all_held "after strut 2's restart"
[ $(( $(fault_word 2) & 1 )) -eq 0 ] || fail "restarted strut 2 claims the e-stop latch"
[ "$(estop_source 2)" -eq 254 ] || fail "restarted strut 2: estop_source $(estop_source 2), not 254"
echo "strut 2 restarted: boot-held (estop_source 254) while its peers report the e-stop"

# --- a clear while the source asserts: refused ----------------------------------------------------
# Not through sb(): $! must be the tool itself, which SIGINT then stops.
"$superball" estop --bus vcan0 >"$work/estop2.txt" 2>&1 &
est=$!
bg+=("$est")
sleep 0.3
candump -L vcan0,480:780 >"$work/clear.log" &
rec=$!
bg+=("$rec")
sleep 0.2
rc=0
sb clear-faults --bus vcan0 --sign-key "$test_key" >"$work/refused.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "clear while asserting: exit 0"
[ "$(grep -c 'refused: estop_asserted' "$work/refused.txt")" -eq 6 ] ||
  fail "clear while asserting: $(cat "$work/refused.txt")"
expect_all_held "after the refused clear"
[ $(( $(fault_word 2) & 1 )) -eq 1 ] || fail "strut 2 did not latch the repeated frame"
for s in 0 1 2 3 4 5; do
  grep -q "strut $s: clear faults refused: estop_asserted" "$work/fw$s.err" ||
    fail "strut $s did not log the refusal"
done
echo "clear while superball estop asserts: refused by six (estop_asserted), logged"

# --- a rogue key and a replayed clear: refused ----------------------------------------------------
kill -INT "$est"
wait "$est" || fail "estop did not stop cleanly on SIGINT: $(cat "$work/estop2.txt")"
grep -q "stopped asserting" "$work/estop2.txt" || fail "estop: $(cat "$work/estop2.txt")"
sleep 0.4
rc=0
sb clear-faults --bus vcan0 --sign-key "$work/rogue" >"$work/rogue.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "rogue key: exit 0"
[ "$(grep -c 'refused: bad_signature' "$work/rogue.txt")" -eq 6 ] || fail "rogue: $(cat "$work/rogue.txt")"
kill "$rec" 2>/dev/null || true
n=$(replay "$work/clear.log")
sleep 0.3
expect_all_held "after the rogue and the replayed clear"
echo "rogue key: refused by six; the refused clear replayed ($n frames): nothing released"

# --- the source ended: the signed clear releases all six, and the robot rolls again -------------
t0=$(date +%s.%N)
sb clear-faults --bus vcan0 --sign-key "$test_key" >"$work/clear.txt" || fail "clear: $(cat "$work/clear.txt")"
t1=$(date +%s.%N)
[ "$(grep -c ': done' "$work/clear.txt")" -eq 6 ] || fail "clear: $(cat "$work/clear.txt")"
sleep 0.1
for s in 0 1 2 3 4 5; do
  [ $(( $(fault_word "$s") & 1 )) -eq 0 ] || fail "strut $s still latched after the clear"
done
setpoints 3
[ "$(boards_changing)" -ge 1 ] || fail "the robot does not roll after the clear"
echo "signed clear after the source ended: six done in $(echo "$t1 - $t0" | bc) s;" \
  "$(boards_changing) boards moved their muscles in the next 3 s"

for s in 0 1 2 3 4 5; do kill "${pids[$s]}"; done
for s in 0 1 2 3 4 5; do wait "${pids[$s]}" 2>/dev/null || true; done
pids=()
for s in 0 1 2 3 4 5; do
  jq -e '.clears_done >= 1 and .clears_refused_estop >= 1 and (.estop_latched | not)' \
    "$work/stats$s.json" >/dev/null || fail "strut $s stats: $(cat "$work/stats$s.json")"
done
echo "e-stop on vcan: ok"
