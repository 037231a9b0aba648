# What the vcan test scripts share, sourced after `set -euo pipefail`: a work directory, the pids
# of the processes a script starts (append to `pids`), and a cleanup that stops them and removes
# the directory on any exit.
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
