# shellcheck shell=bash
# What the vcan test scripts share, sourced after `set -euo pipefail`: a work directory, the pids
# of the processes a script starts, and a cleanup that stops them and removes the directory on any
# exit. `pids`: append, or index by strut where a script kills and restarts boards (`pids[2]`) and
# empties it once it stopped them itself; `bg`: the rest (server, tools, recorders), which that
# leaves running. `sb`: the CLI a script was given as $superball.
work=$(mktemp -d)
pids=()
bg=()
cleanup() {
  for p in "${pids[@]}" "${bg[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
sb() { "${superball:?}" "$@"; }
