#!/bin/sh
# run_fuzzer.sh FUZZER CORPUS SECONDS ARTIFACTS: a short libFuzzer run from the committed corpus
# (what ctest's fuzz.* entries run). New inputs go to a scratch directory, so the corpus stays as
# committed; an input that breaks a property is kept in ARTIFACTS (crash-<sha1>) and named in
# the output. Exit status: the fuzzer's, non-zero on a finding.
set -eu
[ $# -eq 4 ] || { echo "usage: run_fuzzer.sh FUZZER CORPUS SECONDS ARTIFACTS" >&2; exit 2; }
fuzzer=$1
corpus=$2
seconds=$3
artifacts=$4
mkdir -p "$artifacts"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$fuzzer" -max_total_time="$seconds" -seed=1 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$scratch" "$corpus"
