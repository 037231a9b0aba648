#!/usr/bin/env bash
# The e-stop semantics on vcan0 (run through tools/vcan-sandbox; docs/ARCHITECTURE.md, "E-stop
# semantics"), with the virtual robot (`hil serve`) and six strut-fw processes:
#   - e-stop while rolling (`superball estop --duration 1`): all six hold after the source ends;
#   - strut 2 SIGKILLed and restarted: it boots latched from its store (estop_source 10);
#   - all six SIGKILLed and restarted one after another, then all at once: no setpoint changes,
#     all six latched from their stores;
#   - strut 3 restarted on a wiped store (a board that missed the stop) while a forger replays
#     clean status frames of its peers: it latches on their e-stop bits (estop_source 251);
#   - a signed clear while `superball estop` asserts: refused "estop_asserted" by all six, logged;
#   - a clear by a key the boards do not trust, and the recorded clear replayed: refused;
#   - the source stopped, a clear while a node holds a command of session 12 open on every board
#     and answers every challenge query first with forged challenges: refused as stale where
#     signed with a forged one, then done by all six;
#   - the signed clear again: all six carried out, and the robot rolls again.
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

start() {  # start STRUT...: each board keeps its e-stop latch in $work/storeN
  for s in "$@"; do
    mkdir -p "$work/store$s"
    "$strut_fw" --bus vcan0 --strut "$s" --store "$work/store$s" --duration 120 \
      --stats-json "$work/stats$s.json" 2>>"$work/fw$s.err" &
    pids[s]=$!
  done
}
stop() {  # stop STRUT...: SIGKILL, as a power cut or a crash ends a board
  for s in "$@"; do
    kill -9 "${pids[$s]}"
    wait "${pids[$s]}" 2>/dev/null || true
  done
}
# setpoints SECONDS: the muscle_setpoint frames (0x200..0x205) of that long, one "id payload" a line.
setpoints() {
  timeout "$1" candump -L vcan0,200:7F8 | awk '{print $3}' | tr '#' ' ' >"$work/sp.txt" || true
}
# boards_changing: how many boards' setpoints changed in the last capture; boards_seen: sent any.
boards_changing() { sort -u "$work/sp.txt" | awk '{n[$1]++} END {c = 0; for (i in n) if (n[i] > 1) c++; print c}'; }
boards_seen() { awk '{print $1}' "$work/sp.txt" | sort -u | wc -l; }
# max_change_mm: the largest change of one muscle's setpoint in the last capture, in mm (the
# payload is four little-endian 16-bit rest lengths of 0.1 mm).
max_change_mm() {
  awk 'function hex(s,  i, v) {
         v = 0
         for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789ABCDEF", toupper(substr(s, i, 1))) - 1
         return v
       }
       { for (m = 0; m < 4; m++) {
           v = hex(substr($2, 4 * m + 3, 2) substr($2, 4 * m + 1, 2)); k = $1 "/" m
           if (!(k in lo) || v < lo[k]) lo[k] = v
           if (!(k in hi) || v > hi[k]) hi[k] = v } }
       END { d = 0; for (k in lo) if (hi[k] - lo[k] > d) d = hi[k] - lo[k]; printf "%.1f\n", d / 10 }' \
    "$work/sp.txt"
}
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
"$superball" hil serve --bus vcan0 --duration 110 --wait-boards 10 --quiet >"$work/serve.out" \
  2>"$work/serve.err" &
bg+=($!)
start 0 1 2 3 4 5
sleep 4

# --- rolling --------------------------------------------------------------------------------------
setpoints 2
[ "$(boards_changing)" -ge 1 ] || fail "not rolling before the e-stop"
echo "rolling: $(boards_changing) boards moved their muscles in 2 s"
# Clean status frames of struts 0-2 and 4-5 (no e-stop bit), for the forger below.
timeout 2 candump -L vcan0,080:7F8 | awk '{print $3}' >"$work/status_all.txt" || true
while IFS= read -r f; do
  d=${f##*#}
  if [ "${f%%#*}" != 083 ] && [ $((16#${d: -2} & 1)) -eq 0 ]; then echo "$f"; fi
done <"$work/status_all.txt" | head -n 200 >"$work/clean_status.txt" || true
[ "$(wc -l <"$work/clean_status.txt")" -ge 50 ] || fail "no clean status frames to forge with"

# --- e-stop while rolling: a source that asserts 1 s and ends -------------------------------------
sb estop --bus vcan0 --duration 1 >"$work/estop1.txt" 2>&1 || fail "estop: $(cat "$work/estop1.txt")"
sent=$(sed -n 's/^estop: sent \([0-9]*\) frames.*/\1/p' "$work/estop1.txt")
if [ "${sent:-0}" -lt 9 ] || [ "$sent" -gt 12 ]; then fail "1 s at 100 ms: $sent frames"; fi
sleep 0.4  # past the assert timeout: nobody asserts any more
expect_all_held "after the e-stop ended"
for s in 0 1 2 3 4 5; do
  [ $(( $(fault_word "$s") & 1 )) -eq 1 ] || fail "strut $s: e-stop bit not set"
done
[ "$(estop_source 0)" -eq 10 ] || fail "strut 0 names source $(estop_source 0), not the host (10)"
echo "e-stop while rolling: $sent frames in 1 s; six boards latched and hold, source node 10"

# --- strut 2 SIGKILLed and restarted: it boots latched from its store --------------------------
stop 2
sleep 0.3
start 2
sleep 0.5
expect_all_held "after strut 2's restart"
[ $(( $(fault_word 2) & 1 )) -eq 1 ] || fail "restarted strut 2 lost its e-stop latch"
[ "$(estop_source 2)" -eq 10 ] || fail "restarted strut 2: estop_source $(estop_source 2), not 10"
echo "strut 2 restarted: latched from its store (estop_source 10)"

# --- all six restarted one after another, then all at once: nothing ends the stop ---------------
# held_still WHAT: over the next 3 s every board sends setpoints and none changes by more than
# the 0.1 mm a restarted board's first command (its drives' report) may differ by. (Before the
# latch was kept in the store, the boards were released within a second of the last restart and
# moved their muscles by up to 490 mm in the next 4 s.)
held_still() {
  setpoints 3
  local moved
  moved=$(max_change_mm)
  [ "$(boards_seen)" -eq 6 ] || fail "$1: setpoints from $(boards_seen) boards"
  awk -v d="$moved" 'BEGIN { exit !(d <= 0.2) }' || fail "$1: a setpoint moved $moved mm"
  echo "$moved"
}
for s in 0 1 2 3 4 5; do
  stop "$s"
  start "$s"
  sleep 0.3
done
moved_mm=$(held_still "after a rolling restart of all six")
stop 0 1 2 3 4 5
start 0 1 2 3 4 5
moved_at_once_mm=$(held_still "after all six restarted at once")
for s in 0 1 2 3 4 5; do
  [ $(( $(fault_word "$s") & 1 )) -eq 1 ] || fail "strut $s: no e-stop bit after the restarts"
  [ "$(estop_source "$s")" -eq 10 ] || fail "strut $s: estop_source $(estop_source "$s")"
done
echo "all six restarted one after another and at once: largest setpoint change in the next 3 s" \
  "$moved_mm mm and $moved_at_once_mm mm; six latched from their stores (source 10)"

# --- a board that missed the stop, and a forger: it latches on the real e-stop bits --------------
stop 3
rm -rf "$work/store3"
( while :; do while read -r f; do cansend vcan0 "$f"; done <"$work/clean_status.txt"; done ) \
  2>/dev/null &
forger=$!
bg+=("$forger")
start 3
sleep 1
expect_all_held "strut 3 on a new store with a forger"
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "strut 3 on a new store did not latch"
[ "$(estop_source 3)" -eq 251 ] || fail "strut 3: estop_source $(estop_source 3), not 251 (peer)"
kill "$forger" 2>/dev/null || true
wait "$forger" 2>/dev/null || true
echo "strut 3 on a new store, its peers' clean frames forged: latched on their e-stop bits (251)"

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

# --- a node that answers every challenge query first, with forged challenges -------------------
# (With counters, a forged answer made the host sign 0xFFFFFFFF, after which no board ever took a
# command again.) The host signs with the forged challenges first, the boards call them stale,
# the host signs again with the real ones: the key holder's clear goes through.
# Debian's python3: a version manager's shim takes seconds to start in the sandbox.
/usr/bin/python3 "$(dirname "${BASH_SOURCE[0]}")/forge_challenges.py" vcan0 1 \
  >"$work/forger.txt" 2>&1 &
forger=$!
bg+=("$forger")
# And it opens a clear faults of session 12 on all six every 50 ms, never finished (a board with
# one buffer answered every other session "busy" for as long as it did).
( while :; do cansend vcan0 "48C#053F0100"; sleep 0.05; done ) 2>/dev/null &
holder=$!
bg+=("$holder")
for _ in $(seq 50); do grep -q listening "$work/forger.txt" && break; sleep 0.1; done
sb clear-faults --bus vcan0 --sign-key "$test_key" >"$work/forged.txt" ||
  fail "clear with a forger: $(cat "$work/forged.txt")"
kill "$forger" "$holder" 2>/dev/null || true
wait "$forger" "$holder" 2>/dev/null || true
grep -q "forged answers to query" "$work/forger.txt" || fail "the forger answered nothing"
[ "$(grep -c ': done.*forged frames' "$work/forged.txt")" -eq 6 ] ||
  fail "clear with a forger: $(cat "$work/forged.txt")"
for s in 0 1 2 3 4 5; do
  [ $(( $(fault_word "$s") & 1 )) -eq 0 ] || fail "strut $s still latched after the forged round"
done
echo "session 12 held open and forged challenge answers ahead of all six boards: the clear was" \
  "signed again with the real ones and done by six; nothing locks the key holder out"
cansend vcan0 "000#010000"  # latched again, for the clear below
sleep 0.4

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
