# shellcheck shell=bash
# The strut boards' frames on vcan0 for the vcan test scripts (can-utils), sourced after
# tests/lib/vcan_script.sh; each calls the script's own `fail` when the bus stays silent.

# fault_word S: the fault word of strut S's next status frame (payload byte 7).
fault_word() {
  local line
  line=$(timeout 2 candump -L -n 1 "vcan0,08$1:7FF") || fail "no status frame from strut $1"
  echo "$((16#${line: -2}))"
}

# replay LOG: every host frame of class 9 (signed commands, ids 0x480..0x4BF) in a candump -L log,
# sent again in order; prints how many.
replay() {
  local n=0
  while read -r _ _ frame; do
    local id=${frame%%#*}
    if [ $((16#$id)) -ge $((16#480)) ] && [ $((16#$id)) -lt $((16#4C0)) ]; then
      cansend vcan0 "$frame"
      n=$((n + 1))
    fi
  done <"$1"
  [ "$n" -gt 0 ] || fail "replay: no command frames in $1"
  echo "$n"
}

# query_challenges: what a host asks first (command_begin of session 10, query, all six), so that
# every board holds a live challenge, as it would while its key holder works.
query_challenges() {
  cansend vcan0 "48A#013F0000"
}
