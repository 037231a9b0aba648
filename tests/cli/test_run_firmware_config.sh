#!/usr/bin/env bash
# `superball run --firmware-config FILE` runs all six boards with a strut-fw config file: the
# board's own reader refuses a bad file (one line per bad field, non-zero exit), and a good file
# changes what the firmware does, the same way on every run.
#   test_run_firmware_config.sh SUPERBALL
set -euo pipefail
superball="$1"
d="$(mktemp -d)"
trap 'rm -rf "$d"' EXIT
fail() { echo "FAIL $*"; exit 1; }
run() { "$superball" run --start-face 0 --goal 100,0 --seed 3 --duration 6 --quiet --json "$@"; }

printf 'rest_length.min_m = 0.85\nrest_length.max_m = 0.95\n' >"$d/narrow.conf"
printf 'cycle_period_us = 10000\nrest_length.max_m = 2\nbogus = 1\n' >"$d/bad.conf"

rc=0
msg="$(run --firmware-config "$d/bad.conf" 2>&1)" || rc=$?
[ "$rc" -ne 0 ] || fail "a bad config file was run"
[ "$(printf '%s\n' "$msg" | wc -l)" -eq 2 ] || fail "not one line per bad field: $msg"
[[ $msg == *"bad.conf:2: rest_length.max_m = 2 is out of range"* ]] || fail "no range line: $msg"
[[ $msg == *"bad.conf:3: unknown key 'bogus'"* ]] || fail "no unknown-key line: $msg"

plain="$(run | jq -c 'del(.wall_s, .real_time_factor)')"
narrow="$(run --firmware-config "$d/narrow.conf" | jq -c 'del(.wall_s, .real_time_factor)')"
again="$(run --firmware-config "$d/narrow.conf" | jq -c 'del(.wall_s, .real_time_factor)')"
[ "$narrow" = "$again" ] || fail "the same file and seed gave two different runs"
[ "$narrow" != "$plain" ] || fail "narrower rest-length limits changed nothing"
echo "ok: bad file refused in 2 lines; narrow limits change the run, reproducibly"
