#!/usr/bin/env bash
# strut-fw's policy store on vcan0 (run through tools/vcan-sandbox): a store directory that is
# missing or read-only is one line on stderr and the built-in pool with kFaultPoolInvalid (bit 6),
# stopped (it cannot keep an e-stop), never an exit; a slot signed by a key the board does not
# trust falls back the same way; a slot signed by the build's test key (the key compiled in by
# default) is the pool that runs. The stores made here by hand have history but no safety record,
# as one from before it: one more line says so, and the board stays stopped until a signed clear.
#   strut_fw_store_vcan.sh STRUT_FW SUPERBALL TEST_KEY_DIR POOL_JSON
set -euo pipefail
strut_fw=$1 superball=$2 test_key=$3 pool=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# shellcheck source=tests/lib/store_marker.sh
source "$(dirname "${BASH_SOURCE[0]}")/../lib/store_marker.sh"

# run NAME STORE: strut-fw for 0.3 s with --store STORE; its stderr in NAME.err, stats NAME.json.
run() {
  local rc=0
  "$strut_fw" --bus vcan0 --strut 1 --store "$2" --duration 0.3 --stats-json "$work/$1.json" \
    2>"$work/$1.err" || rc=$?
  [ "$rc" -eq 0 ] || fail "$1: strut-fw exited with $rc: $(cat "$work/$1.err")"
}
num() { sed -n "s/.*\"$2\": \([0-9]*\).*/\1/p" "$work/$1.json"; }
expect_builtin() {
  grep -q '"pool_source": "builtin"' "$work/$1.json" || fail "$1: not the built-in pool"
  [ $(($(num "$1" fault_history) & 64)) -ne 0 ] || fail "$1: no kFaultPoolInvalid"
  [ "$(grep -cv 'safety record missing' "$work/$1.err")" -eq 1 ] ||
    fail "$1: expected one line, got: $(cat "$work/$1.err")"
  grep -q "$2" "$work/$1.err" || fail "$1: '$2' not in: $(cat "$work/$1.err")"
  grep -q '"estop_latched": true' "$work/$1.json" || fail "$1: not stopped"
}

run missing "$work/no-such-dir"
expect_builtin missing "does not exist; running the built-in pool"

# A read-only mount in a private mount namespace (root writes through any file mode).
mkdir "$work/ro"
if unshare --mount true 2>/dev/null; then
  rc=0
  unshare --mount bash -c 'mount -t tmpfs -o ro none "$1" && exec "$2" --bus vcan0 --strut 1 \
    --store "$1" --duration 0.3 --stats-json "$3" 2>"$4"' _ "$work/ro" "$strut_fw" \
    "$work/ro.json" "$work/ro.err" || rc=$?
  [ "$rc" -eq 0 ] || fail "read-only: strut-fw exited with $rc: $(cat "$work/ro.err")"
  expect_builtin ro "is not writable: Read-only file system; running the built-in pool"
else
  echo "note: no mount namespaces here; the read-only mount case is skipped"
fi

# Slot 0 active, holding POOL as version 91, signed by the given key.
store_with() {
  mkdir -p "$work/$1"
  sed 's/"version": [0-9]*/"version": 91/' "$pool" >"$work/$1.pool.json"
  "$superball" pool sign "$work/$1.pool.json" --key "$2" --record "$work/$1/slot0.bin" >/dev/null
  write_marker "$work/$1/active" 0
}
"$superball" keys generate "$work/stranger" >/dev/null
store_with foreign "$work/stranger"
run foreign "$work/foreign"
expect_builtin foreign "signed by an untrusted key"

store_with trusted "$test_key"
run trusted "$work/trusted"
grep -q '"pool_source": "store"' "$work/trusted.json" || fail "trusted: $(cat "$work/trusted.json")"
[ "$(num trusted pool_version)" -eq 91 ] || fail "trusted: pool version $(num trusted pool_version)"
[ $(($(num trusted fault_history) & 64)) -eq 0 ] || fail "trusted: kFaultPoolInvalid set"
[ "$(cat "$work/trusted.err")" = "strut-fw: strut 1: safety record missing in the store: the board stays stopped until a signed clear faults" ] ||
  fail "trusted: $(cat "$work/trusted.err")"
grep -q '"safety_boot_state": "safety record missing"' "$work/trusted.json" ||
  fail "trusted: $(cat "$work/trusted.json")"
# A new board's store (blank): nothing to say, and it is not stopped.
mkdir "$work/blank"
run blank "$work/blank"
[ ! -s "$work/blank.err" ] || fail "blank: $(cat "$work/blank.err")"
grep -q '"estop_latched": false' "$work/blank.json" || fail "blank: $(cat "$work/blank.json")"
[ -f "$work/blank/safety" ] || fail "blank: no safety record written"
echo "strut-fw store on vcan: ok"
