#!/usr/bin/env bash
# Activation and the signed commands on vcan0 (run through tools/vcan-sandbox), against six
# strut-fw processes with a store each:
#   - a second tool (a host that sent upload_begin and fell silent) holds every board: the upload
#     is "busy (held by session 12)" on each; two real tools at once: a board written by one is
#     busy for the other, never both half-way;
#   - `upload --activate`: every board stores and activates the pool; the status frames agree;
#   - a board killed mid-transfer and restarted keeps its old pool and slots; activation while it
#     holds another version: nobody switches, the tool names the board; after a retry of its
#     upload the activation succeeds;
#   - activations and clear-faults replayed from a candump log are refused ("replayed"), a rogue
#     key ("bad_signature") too, and change nothing;
#   - then `hil run --store` on the same stores: the robot rolls with the activated pool.
#   activate_vcan.sh STRUT_FW SUPERBALL TEST_KEY_DIR POOL_JSON
set -euo pipefail
strut_fw=$1 superball=$2 test_key=$3 pool=$4
# shellcheck source=tests/lib/vcan_script.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/vcan_script.sh"
# shellcheck source=tests/lib/board_frames.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/board_frames.sh"
fail() { echo "FAIL: $*" >&2; exit 1; }

for v in 4242 4343 4444; do
  sed "s/\"version\": [0-9]*/\"version\": $v/" "$pool" >"$work/p$v.json"
  sb pool sign "$work/p$v.json" --key "$test_key" --record "$work/p$v.bin" >/dev/null
done
sb keys generate "$work/rogue" >/dev/null

fw_args=()  # more strut-fw arguments for the next start
start() {  # start STRUT...: strut-fw with the store $work/hil/strutN (what hil run --store uses)
  for s in "$@"; do
    mkdir -p "$work/hil/strut$s"
    "$strut_fw" --bus vcan0 --strut "$s" --store "$work/hil/strut$s" --duration 120 \
      "${fw_args[@]}" 2>>"$work/fw$s.err" &
    pids[s]=$!
  done
  sleep 0.5
}
marker_slot() {  # marker_slot S: the newest slot in strut S's activation marker ("0 crc32=...")
  cut -d' ' -f1 "$work/hil/strut$1/active"
}
running_version() {  # running_version: the six boards' pool versions (low 16) from `pools`
  sb pools --bus vcan0 --json | jq -r '[.boards[].running.version_low16] | map(tostring) | join(",")'
}

start 0 1 2 3 4 5
# Every board listens before the silent tool's frame goes out (a loaded machine starts them late).
for s in 0 1 2 3 4 5; do fault_word "$s" >/dev/null; done

# --- a silent second tool holds the boards: busy, with its session ------------------------------
# upload_begin of session 12 to all six: size 232, version 1, CRC 0 (payload word 0x3A3F | 1<<16).
cansend vcan0 "38C#3F3A010000000000"
rc=0
sb upload --bus vcan0 "$work/p4242.json" --retries 0 --quiet >"$work/busy.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "held by another session: exit 0"
[ "$(grep -c 'aborted: busy (held by session 12)' "$work/busy.txt")" -eq 6 ] ||
  fail "busy: $(cat "$work/busy.txt")"
sleep 1.2  # the boards drop a holder silent for 1 s

# --- upload --activate: all six, and the status frames agree -------------------------------------
candump -L vcan0,480:780 >"$work/commands.log" &
bg+=($!)
sleep 0.2
t0=$(date +%s.%N)
sb upload --bus vcan0 "$work/p4242.json" --activate --sign-key "$test_key" --json --quiet \
  >"$work/act.json" || fail "upload --activate: $(cat "$work/act.json")"
t1=$(date +%s.%N)
jq -e '.ok and .activation.ok and ([.activation.boards[] | select(.text == "activated")] | length == 6)' \
  "$work/act.json" >/dev/null || fail "activation: $(cat "$work/act.json")"
sleep 0.1
[ "$(running_version)" = "4242,4242,4242,4242,4242,4242" ] || fail "status frames: $(running_version)"
sb pools --bus vcan0 >"$work/pools.txt" || fail "pools after activation: $(cat "$work/pools.txt")"
sb pools --bus vcan0 --json >"$work/pools.json" || fail "pools --json after activation"
jq -e '[.boards[].slots[0] | .signer == "robot_key" and .origin == "evol" and .role == "active"] | all' \
  "$work/pools.json" >/dev/null || fail "pools: signer/origin/role of slot 0: $(cat "$work/pools.json")"
for s in 0 1 2 3 4 5; do
  [ "$(marker_slot "$s")" = "0" ] || fail "strut $s marker: $(cat "$work/hil/strut$s/active")"
done
echo "upload + activation of six boards: upload $(jq .elapsed_s "$work/act.json") s," \
  "activation $(jq .activation.elapsed_s "$work/act.json") s, $(jq .frames_sent "$work/act.json")" \
  "upload frames (tool: $(echo "$t1 - $t0" | bc) s)"

# --- two tools at once: a board written by one is busy for the other -----------------------------
sb upload --bus vcan0 "$work/p4343.json" --session 10 --retries 0 --quiet >"$work/two10.txt" &
a=$!
sb upload --bus vcan0 "$work/p4343.json" --session 11 --retries 0 --quiet >"$work/two11.txt" &
b=$!
wait "$a" || true
wait "$b" || true
for s in 0 1 2 3 4 5; do
  l10=$(grep "^strut $s:" "$work/two10.txt") l11=$(grep "^strut $s:" "$work/two11.txt")
  case "$l10|$l11" in
    *": ok|"*": ok" | *": ok|"*"busy (held by session 10)"* | *"busy (held by session 11)"*"|"*": ok") ;;
    *) fail "two tools, strut $s: [$l10] [$l11]" ;;
  esac
  cmp -s "$work/hil/strut$s/slot1.bin" "$work/p4343.bin" || fail "two tools: strut $s slot 1"
done
echo "two tools: $(grep -c busy "$work/two10.txt" "$work/two11.txt" | tr '\n' ' ')busy answers"

# --- a board killed mid-transfer: old pool kept, activation refused for all, retry succeeds ------
(timeout 5 candump -n 1 vcan0,402:7FF >/dev/null && kill -9 "${pids[2]}") &
killer=$!
# candump must listen before the upload's first frame, or it misses strut 2's begin ack (seen
# under load: "strut 2 was not killed mid-transfer").
sleep 0.3
rc=0
sb upload --bus vcan0 "$work/p4444.json" --retries 0 --quiet >"$work/killed.txt" || rc=$?
wait "$killer" || fail "strut 2 was not killed mid-transfer"
[ "$rc" -ne 0 ] || fail "a board killed mid-transfer: exit 0: $(cat "$work/killed.txt")"
grep -q "^strut 2: \(timed out\|aborted\)" "$work/killed.txt" || fail "killed: $(cat "$work/killed.txt")"
start 2
cmp -s "$work/hil/strut2/slot1.bin" "$work/p4343.bin" || fail "strut 2: slot 1 changed by a cut upload"
[ "$(marker_slot 2)" = "0" ] || fail "strut 2: marker changed"
[ "$(running_version)" = "4242,4242,4242,4242,4242,4242" ] || fail "after the kill: $(running_version)"
rc=0
sb activate --bus vcan0 "$work/p4444.json" --sign-key "$test_key" >"$work/partial.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "activation with strut 2 holding another version: exit 0"
grep -q "^strut 2: does not hold version 4444" "$work/partial.txt" || fail "partial: $(cat "$work/partial.txt")"
grep -q "^activation: not sent: nobody switched" "$work/partial.txt" || fail "partial: $(cat "$work/partial.txt")"
[ "$(running_version)" = "4242,4242,4242,4242,4242,4242" ] || fail "nobody switches: $(running_version)"
sb upload --bus vcan0 "$work/p4444.json" --struts 2 --quiet >/dev/null || fail "retry on strut 2"
cmp -s "$work/hil/strut2/slot1.bin" "$work/p4444.bin" || fail "strut 2: retry did not store 4444"
sb activate --bus vcan0 "$work/p4444.json" --sign-key "$test_key" >"$work/all.txt" ||
  fail "activation after the retry: $(cat "$work/all.txt")"
[ "$(running_version)" = "4444,4444,4444,4444,4444,4444" ] || fail "4444: $(running_version)"
sb roll-back --bus vcan0 --sign-key "$test_key" >"$work/back.txt" || fail "roll-back: $(cat "$work/back.txt")"
[ "$(running_version)" = "4242,4242,4242,4242,4242,4242" ] || fail "rolled back: $(running_version)"

# --- replayed activations from the candump log: refused, nothing changes --------------------------
kill "${bg[0]}" 2>/dev/null || true
timeout 3 candump -L vcan0,4C0:7C0 >"$work/replies.log" &
listener=$!
sleep 0.2
query_challenges  # the boards hold a live challenge, which the recording does not name
sleep 0.05
n=$(replay "$work/commands.log")
sleep 0.5
kill "$listener" 2>/dev/null || true
wait "$listener" 2>/dev/null || true
[ "$(running_version)" = "4242,4242,4242,4242,4242,4242" ] || fail "after the replay: $(running_version)"
# command_reply (0x4C0..0x4C5) payload byte 2 is the result: 04 stale_challenge.
stale() {
  awk '{split($3, f, "#"); if (f[1] < "4C8" && substr(f[2], 5, 2) == "04") n++} END {print n + 0}' "$1"
}
replayed=$(stale "$work/replies.log")
[ "$replayed" -ge 6 ] || fail "replayed answers: $replayed: $(cat "$work/replies.log")"
echo "replayed $n recorded command frames with live challenges held: $replayed answers" \
  "'stale_challenge', nothing changed"

# --- clear faults: signed, not replayable, not by a rogue ----------------------------------------
cansend vcan0 "000#010000"
sleep 0.1
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "e-stop not latched"
sleep 0.3  # the frame asserts for 300 ms (kEstopAssertTimeout_us); a clear before is refused
candump -L vcan0,480:780 >"$work/clear.log" &
rec=$!
sleep 0.2
sb clear-faults --bus vcan0 --sign-key "$test_key" >"$work/clear.txt" || fail "clear: $(cat "$work/clear.txt")"
sleep 0.1
kill "$rec" 2>/dev/null || true
[ $(( $(fault_word 3) & 1 )) -eq 0 ] || fail "clear-faults did not release the e-stop"
cansend vcan0 "000#010000"
sleep 0.1
query_challenges
replay "$work/clear.log" >/dev/null
sleep 0.3
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "a replayed clear-faults released the e-stop"
rc=0
sb clear-faults --bus vcan0 --sign-key "$work/rogue" >"$work/rogue.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "rogue key: exit 0"
[ "$(grep -c 'refused: bad_signature' "$work/rogue.txt")" -eq 6 ] || fail "rogue: $(cat "$work/rogue.txt")"
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "a rogue key released the e-stop"
sb clear-faults --bus vcan0 --sign-key "$test_key" >/dev/null || fail "clear after the rogue"
sleep 0.1
[ $(( $(fault_word 3) & 1 )) -eq 0 ] || fail "the last clear did not release the e-stop"
echo "clear-faults: signed ok; replayed and rogue refused"

# --- after a reboot (no challenge kept anywhere) the recorded clear is still refused ---------------
for s in 0 1 2 3 4 5; do kill "${pids[$s]}"; done
wait "${pids[@]}" 2>/dev/null || true
start 0 1 2 3 4 5
cansend vcan0 "000#010000"
sleep 0.1
replay "$work/clear.log" >/dev/null
sleep 0.3
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "after a reboot a replayed clear-faults released the e-stop"

# --- boards of another robot that trust the same key: robot 1's commands are not theirs ---------
for s in 0 1 2 3 4 5; do kill "${pids[$s]}"; done
wait "${pids[@]}" 2>/dev/null || true
echo "command.robot_id = 2" >"$work/robot2.conf"
fw_args=(--config "$work/robot2.conf")
start 0 1 2 3 4 5
fw_args=()
sleep 0.4  # the e-stop frame no longer asserts; the latch is in the stores
timeout 2 candump -L vcan0,4C0:7F8 >"$work/robot2.log" &
listener=$!
sleep 0.2
query_challenges
replay "$work/clear.log" >/dev/null
wait "$listener" 2>/dev/null || true
# command_reply payload byte 2: 0C wrong_robot.
wrong=$(awk '{split($3, f, "#"); if (substr(f[2], 5, 2) == "0C") n++} END {print n + 0}' "$work/robot2.log")
[ "$wrong" -ge 6 ] || fail "robot 1's clear at robot 2: $wrong wrong_robot: $(cat "$work/robot2.log")"
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "robot 1's recorded clear released robot 2"
rc=0
sb clear-faults --bus vcan0 --sign-key "$test_key" --robot-id 1 >"$work/robot1.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "clear for robot 1 at robot 2: exit 0"
[ "$(grep -c 'names robot 2' "$work/robot1.txt")" -eq 6 ] || fail "robot 1: $(cat "$work/robot1.txt")"
[ $(( $(fault_word 3) & 1 )) -eq 1 ] || fail "a clear for robot 1 released robot 2"
sb clear-faults --bus vcan0 --sign-key "$test_key" --robot-id 2 --json >"$work/robot2.json" ||
  fail "clear for robot 2: $(cat "$work/robot2.json")"
jq -e '.ok and ([.boards[] | select(.robot_id == 2 and .ok)] | length == 6)' "$work/robot2.json" \
  >/dev/null || fail "clear for robot 2: $(cat "$work/robot2.json")"
sleep 0.1
[ $(( $(fault_word 3) & 1 )) -eq 0 ] || fail "the clear for robot 2 did not release it"
echo "robot 2 (same key): robot 1's recorded clear refused by six (wrong_robot), a clear for" \
  "robot 1 not signed, the clear for robot 2 done by six"
for s in 0 1 2 3 4 5; do kill "${pids[$s]}"; done
wait "${pids[@]}" 2>/dev/null || true
pids=()

# --- the robot rolls with the activated pool ------------------------------------------------------
sb hil run --bus vcan0 --duration 8 --store "$work/hil" --log-dir "$work/hillog" \
  >"$work/hil.json" 2>"$work/hil.err" || fail "hil run --store: $(tail -3 "$work/hil.err")"
for s in 0 1 2 3 4 5; do
  grep -q '"pool_version": 4242' "$work/hillog/strut$s.run0.json" || fail "hil strut $s: not 4242"
  grep -q '"pool_source": "store"' "$work/hillog/strut$s.run0.json" || fail "hil strut $s: not the store"
done
flops=$(jq '.flops' "$work/hil.json")
[ "$flops" -ge 1 ] || fail "the robot did not roll: $(jq -c '{flops, progress_toward_goal_m}' "$work/hil.json")"
echo "hil run with the activated pool: $flops flops, $(jq .progress_toward_goal_m "$work/hil.json") m toward the goal"
echo "activation on vcan: ok"
