#!/usr/bin/env bash
# `superball train flop --from-pool POOL`: the run starts from the pool (the pool file, its CRC
# and its targets recorded in the checkpoint and the new pool's origin), and --resume refuses it
# (a resumed run takes its start from its checkpoint); --stop-penalty-bound needs --penalise-stops.
# The record names the pool relative to the repository and the output by its name only, so a
# committed pool's origin reads the same on every machine.
#   test_train_from_pool.sh SUPERBALL POOL REPO
set -euo pipefail
superball="$1" pool="$2" repo="$3"
pool_in_repo="${pool#"$repo"/}"
d="$(mktemp -d)"
trap 'rm -rf "$d"' EXIT
fail() { echo "FAIL $*"; exit 1; }
tiny=(--generations 1 --teams 2 --population 2 --episode-s 2 --settle-s 0.5 --validation-episodes 1
  --threads 1 --quiet)

"$superball" train flop --out "$d/run" --from-pool "$pool" "${tiny[@]}" >/dev/null
# The pool's float targets, as doubles: compared to 0.1 mm, the file's precision.
tenths_mm='map(map(. * 10000 | round))'
want="$(jq -c "[.targets_m.closed, .targets_m.open] | transpose | $tenths_mm" "$pool")"
got="$(jq -c ".options.initial_team | $tenths_mm" "$d/run/checkpoint.json")"
[ "$got" = "$want" ] || fail "checkpoint's initial team $got is not the pool's $want"
crc="$(jq -r .crc32 "$pool")"
[ "$(jq -r '.options.initial_pool' "$d/run/checkpoint.json")" = "$pool_in_repo (CRC $crc)" ] || fail "pool file and CRC not recorded"
jq -e '.origin.config.initial_pool' "$d/run/pool.json" >/dev/null || fail "the new pool's origin does not say where it started"
command="$(jq -r '.origin.command' "$d/run/pool.json")"
[[ $command == "superball train flop --out run --from-pool $pool_in_repo --generations 1 "* ]] ||
  fail "recorded command: $command"
[[ $command != *"$d"* && $command != *"$repo"* ]] || fail "a machine's path in the record: $command"

rc=0
msg="$("$superball" train flop --resume "$d/run" --from-pool "$pool" --generations 2 2>&1)" || rc=$?
[ "$rc" -ne 0 ] || fail "--resume with --from-pool was run"
[[ $msg == *"--from-pool cannot be given with it"* ]] || fail "no clear refusal: $msg"
rc=0
msg="$("$superball" train sine --out "$d/sine" --from-pool "$pool" "${tiny[@]}" 2>&1)" || rc=$?
[ "$rc" -ne 0 ] || fail "a sine run took a pool"
[ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "not one line: $msg"
rc=0
msg="$("$superball" train flop --out "$d/bound" --stop-penalty-bound 3 "${tiny[@]}" 2>&1)" || rc=$?
[ "$rc" -ne 0 ] || fail "--stop-penalty-bound without --penalise-stops was run"
[[ $msg == *"requires --penalise-stops"* ]] || fail "no clear refusal: $msg"
echo "ok: started from the pool and recorded it; --resume and sine refuse --from-pool; a stop bound needs --penalise-stops"
