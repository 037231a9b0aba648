#!/usr/bin/env bash
# The CAN pool upload on vcan0 (run through tools/vcan-sandbox): six strut-fw processes with a
# store each; `superball upload` writes a pool signed by the build's test key into every board's
# inactive slot, byte for byte the record `pool sign --record` makes; an unsigned pool and a
# malformed file are refused before the first frame; a board that is not running is reported
# timed out with a non-zero exit while the others are written; `superball pools` lists the slots
# and says whether the boards agree; `hil run --store` gives the boards their stores.
#   upload_vcan.sh STRUT_FW SUPERBALL TEST_KEY_DIR POOL_JSON
set -euo pipefail
strut_fw=$1 superball=$2 test_key=$3 pool=$4
# shellcheck source=tests/lib/vcan_script.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/vcan_script.sh"
# shellcheck source=tests/lib/store_marker.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/store_marker.sh"
fail() { echo "FAIL: $*" >&2; exit 1; }

sed 's/"version": [0-9]*/"version": 4242/' "$pool" >"$work/signed.json"
"$superball" pool sign "$work/signed.json" --key "$test_key" --record "$work/expected.bin" >/dev/null

# start STRUTS...: one strut-fw per strut, each with its own store directory.
start() {
  for s in "$@"; do
    mkdir -p "$work/store$s"
    "$strut_fw" --bus vcan0 --strut "$s" --store "$work/store$s" --duration 60 \
      --stats-json "$work/fw$s.json" 2>"$work/fw$s.err" &
    pids+=($!)
  done
  sleep 0.5
}

# Refused before the first frame: nothing of class 7 is ever sent (no board is running yet).
cp "$pool" "$work/unsigned.json"
rc=0
"$superball" upload --bus vcan0 "$work/unsigned.json" 2>"$work/unsigned.err" || rc=$?
[ "$rc" -ne 0 ] || fail "unsigned pool: exit 0"
grep -q "refused before upload: unsigned" "$work/unsigned.err" || fail "unsigned: $(cat "$work/unsigned.err")"
echo '{"version": 1' >"$work/malformed.json"
rc=0
"$superball" upload --bus vcan0 "$work/malformed.json" 2>"$work/malformed.err" || rc=$?
[ "$rc" -ne 0 ] || fail "malformed pool: exit 0"
[ "$(wc -l <"$work/malformed.err")" -eq 1 ] || fail "malformed: $(cat "$work/malformed.err")"

start 0 1 2 3 4 5
t0=$(date +%s.%N)
"$superball" upload --bus vcan0 "$work/signed.json" --json --quiet >"$work/all.json" \
  || fail "upload to six boards: $(cat "$work/all.json")"
t1=$(date +%s.%N)
grep -q '"ok": true' "$work/all.json" || fail "upload: $(cat "$work/all.json")"
for s in 0 1 2 3 4 5; do
  [ -f "$work/store$s/slot0.bin" ] || fail "strut $s: no slot0.bin"
  cmp -s "$work/store$s/slot0.bin" "$work/expected.bin" || fail "strut $s: slot 0 differs"
  [ ! -f "$work/store$s/active" ] || [ "$(cat "$work/store$s/active")" = "" ] ||
    fail "strut $s: the upload activated something: $(cat "$work/store$s/active")"
done
echo "six boards: $(sed -n 's/.*"frames_sent": \([0-9]*\).*/\1/p' "$work/all.json") frames sent," \
  "$(sed -n 's/.*"elapsed_s": \([0-9.]*\).*/\1/p' "$work/all.json") s (tool: $(echo "$t1 - $t0" | bc) s)"

# superball pools: six boards, slot 0 holds the upload (inactive), all run the built-in pool.
"$superball" pools --bus vcan0 --json >"$work/pools.json" || fail "pools: $(cat "$work/pools.json")"
grep -q '"synchronised": true' "$work/pools.json" || fail "pools: $(cat "$work/pools.json")"
[ "$(grep -c '"version_low24": 4242' "$work/pools.json")" -eq 6 ] ||
  fail "pools: slot 0 is not 4242 everywhere: $(cat "$work/pools.json")"

# Strut 5 stopped: the others are written again (into slot 1, slot 0 being inactive too: any
# inactive slot), strut 5 times out, the exit is non-zero.
kill "${pids[5]}"
wait "${pids[5]}" 2>/dev/null || true
rc=0
"$superball" upload --bus vcan0 "$work/signed.json" --retries 0 --quiet >"$work/five.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "a dead board: exit 0: $(cat "$work/five.txt")"
grep -q "^strut 5: timed out" "$work/five.txt" || fail "strut 5: $(cat "$work/five.txt")"
[ "$(grep -c ': ok$' "$work/five.txt")" -eq 5 ] || fail "five boards: $(cat "$work/five.txt")"
rc=0
"$superball" pools --bus vcan0 >"$work/pools5.txt" || rc=$?
[ "$rc" -ne 0 ] || fail "pools with a silent board: exit 0"
grep -q "^synchronised: no: strut 5 sent no status frame" "$work/pools5.txt" ||
  fail "pools: $(cat "$work/pools5.txt")"

# hil run --store: each board gets DIR/strutN; with the uploaded record active there, all six
# run it (a real activation over CAN is not there yet: the marker is written by hand).
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
wait 2>/dev/null || true
pids=()
for s in 0 1 2 3 4 5; do
  mkdir -p "$work/hil/strut$s"
  cp "$work/expected.bin" "$work/hil/strut$s/slot0.bin"
  write_marker "$work/hil/strut$s/active" 0
done
"$superball" hil run --bus vcan0 --duration 1 --store "$work/hil" --log-dir "$work/hillog" \
  >"$work/hil.json" 2>"$work/hil.err" || fail "hil run --store: $(tail -3 "$work/hil.err")"
for s in 0 1 2 3 4 5; do
  grep -q '"pool_source": "store"' "$work/hillog/strut$s.run0.json" ||
    fail "hil strut $s: $(cat "$work/hillog/strut$s.run0.json")"
  grep -q '"pool_version": 4242' "$work/hillog/strut$s.run0.json" ||
    fail "hil strut $s: not version 4242"
done
echo "upload on vcan: ok"
