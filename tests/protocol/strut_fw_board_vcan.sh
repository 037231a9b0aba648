#!/usr/bin/env bash
# strut-fw's board options on vcan0 (run through tools/vcan-sandbox, as root): systemd's watchdog
# on a notification socket this script binds (READY=1 after setup, WATCHDOG=1 kicks at most every
# 100 ms, STOPPING=1 at the clean stop), locked memory and SCHED_FIFO, and a --config file's cycle
# period in effect; an explicit watchdog device that is not there stops it in one line.
#   strut_fw_board_vcan.sh STRUT_FW
set -euo pipefail
strut_fw=$1
work=$(mktemp -d)
listener=
trap '[ -z "$listener" ] || kill "$listener" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# What systemd would do: bind the notify socket, keep every datagram, one per line.
python3 - "$work/notify" "$work/notify.log" "$work/stop" <<'PY' &
import os, socket, sys, time
path, log, stop = sys.argv[1:4]
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(path)
s.settimeout(0.1)
end = time.monotonic() + 60
with open(log, "w") as out:
    while time.monotonic() < end and not os.path.exists(stop):
        try:
            out.write(s.recv(256).decode() + "\n")
            out.flush()
        except socket.timeout:
            pass
PY
listener=$!
for _ in $(seq 100); do [ -S "$work/notify" ] && break; sleep 0.05; done
[ -S "$work/notify" ] || fail "the notify listener did not start"

printf '# a slower board\ncycle_period_us = 20000\n' >"$work/slow.conf"
rc=0
mkdir "$work/store"
NOTIFY_SOCKET=$work/notify "$strut_fw" --bus vcan0 --strut 2 --store "$work/store" --duration 2 \
  --watchdog systemd --rt-priority 10 --config "$work/slow.conf" --stats-json "$work/stats.json" \
  2>"$work/err" || rc=$?
[ "$rc" -eq 0 ] || fail "strut-fw exited with $rc: $(cat "$work/err")"
sleep 0.3
touch "$work/stop"
wait "$listener" || true
listener=
cat "$work/stats.json"
num() { sed -n "s/.*\"$1\": \([0-9]*\).*/\1/p" "$work/stats.json"; }

[ ! -s "$work/err" ] || fail "expected nothing on stderr as root, got: $(cat "$work/err")"
grep -q '"memory_locked": true' "$work/stats.json" || fail "memory not locked"
grep -q '"sched_fifo": true' "$work/stats.json" || fail "not SCHED_FIFO"
grep -q '"watchdog": "systemd"' "$work/stats.json" || fail "not systemd's watchdog"
# 2 s at the config's 20 ms: 100 periods, run or skipped.
periods=$(($(num cycles) + $(num skipped_cycles)))
[ "$periods" -ge 98 ] && [ "$periods" -le 100 ] || fail "$periods periods in 2 s at 20 ms"
kicks=$(num watchdog_kicks)
[ "$kicks" -ge 10 ] && [ "$kicks" -le 21 ] || fail "$kicks kicks in 2 s (at most every 100 ms)"
[ "$(num watchdog_kick_failures)" -eq 0 ] || fail "failed kicks"
[ "$(head -n1 "$work/notify.log")" = "READY=1" ] || fail "first datagram: $(head -n1 "$work/notify.log")"
[ "$(tail -n1 "$work/notify.log")" = "STOPPING=1" ] || fail "last datagram: $(tail -n1 "$work/notify.log")"
heard=$(grep -c '^WATCHDOG=1$' "$work/notify.log" || true)
[ "$heard" -eq "$kicks" ] || fail "$kicks kicks counted, $heard heard"
echo "ok: $periods periods, $kicks kicks heard, SCHED_FIFO and locked memory"

rc=0
"$strut_fw" --bus vcan0 --strut 2 --store "$work/store" --duration 0.2 \
  --watchdog "dev:$work/no-watchdog" 2>"$work/dev.err" || rc=$?
[ "$rc" -eq 2 ] || fail "missing watchdog device: exit $rc"
[ "$(wc -l <"$work/dev.err")" -eq 1 ] || fail "expected one line, got: $(cat "$work/dev.err")"
grep -q "cannot open watchdog $work/no-watchdog: No such file or directory" "$work/dev.err" ||
  fail "not the missing device: $(cat "$work/dev.err")"
echo "ok: $(cat "$work/dev.err")"

# Send failures: vcan0 down for 0.3 s while the board runs. The frames lost are counted, the node
# knew its status frames were not sent, and the bus-error fault (bit 7) was raised.
"$strut_fw" --bus vcan0 --strut 2 --store "$work/store" --duration 1.5 --stats-json "$work/down.json" \
  2>"$work/down.err" &
board=$!
sleep 0.5
ip link set down dev vcan0
sleep 0.3
ip link set up dev vcan0
rc=0
wait "$board" || rc=$?
[ "$rc" -eq 0 ] || fail "strut-fw with the link down a while exited with $rc: $(cat "$work/down.err")"
cat "$work/down.json"
dnum() { sed -n "s/.*\"$1\": \([0-9]*\).*/\1/p" "$work/down.json"; }
[ "$(dnum tx_failures)" -ge 10 ] || fail "frames lost while down not counted"
[ "$(dnum tx_failed_batches)" -ge 10 ] || fail "failed cycles not counted"
[ "$(dnum status_send_failures)" -ge 10 ] || fail "the node did not know its status was not sent"
[ $(($(dnum fault_history) & 128)) -ne 0 ] || fail "no kFaultBusError"
[ "$(dnum tx_frames)" -ge 50 ] || fail "the board did not send again after the link came back"
echo "ok: link down 0.3 s: $(dnum tx_failures) frames lost in $(dnum tx_failed_batches) cycles, bus-error fault set"
