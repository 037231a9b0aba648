#!/usr/bin/env bash
# tools/lib/check-demo-summary passes a healthy summary and fails each kind of broken one, with one
# line that says why.
#   test_check_demo_summary.sh CHECKER
set -euo pipefail
checker="$1"
d="$(mktemp -d)"
trap 'rm -rf "$d"' EXIT
failures=0

healthy='{"errors": [], "processes": [{},{},{},{},{},{}], "all_alive_at_start": true,
          "struts_alive_min": 6, "progress_toward_goal_m": 4.2}'

expect() {  # expect pass|fail NAME JSON_OR_EMPTY [expected text in the message]
  local want="$1" name="$2" json="$3" text="${4:-}" f="$d/$2.json" rc=0 msg
  if [ "$json" != "<none>" ]; then printf '%s\n' "$json" >"$f"; fi
  msg="$("$checker" "$f" 2>&1)" || rc=$?
  if [ "$want" = pass ] && [ "$rc" -ne 0 ]; then
    echo "FAIL $name: expected a pass, got exit $rc: $msg"
    failures=$((failures + 1))
  elif [ "$want" = fail ] && [ "$rc" -eq 0 ]; then
    echo "FAIL $name: expected a failure, got: $msg"
    failures=$((failures + 1))
  elif [ "$want" = fail ] && [ "$(printf '%s\n' "$msg" | wc -l)" -ne 1 ]; then
    echo "FAIL $name: the failure is not one line: $msg"
    failures=$((failures + 1))
  elif [ -n "$text" ] && [[ $msg != *"$text"* ]]; then
    echo "FAIL $name: message lacks '$text': $msg"
    failures=$((failures + 1))
  else
    echo "ok   $name: $msg"
  fi
}

expect pass healthy "$healthy"
expect fail missing "<none>" "no summary"
expect fail blank "" "not a JSON object"
expect fail not_json "progress 4.2" "not a JSON object"
expect fail errors "$(jq -c '.errors = ["strut-fw 3 ended on its own"]' <<<"$healthy")" "ended on its own"
expect fail board_missing_at_start "$(jq -c '.all_alive_at_start = false' <<<"$healthy")" "not all 6 boards"
expect fail board_died "$(jq -c '.struts_alive_min = 5' <<<"$healthy")" "not all 6 boards"
blip='[{"alive": false, "strut": 3, "t_s": 24.30}, {"alive": true, "strut": 3, "t_s": 24.31}]'
expect pass status_blip "$(jq -c --argjson e "$blip" '.struts_alive_min = 5 | .struts_alive = 6 | .duration_s = 60 | .alive_events = $e' <<<"$healthy")"
gone='[{"alive": false, "strut": 3, "t_s": 20.0}, {"alive": true, "strut": 3, "t_s": 22.0}]'
expect fail board_gone_2s "$(jq -c --argjson e "$gone" '.struts_alive_min = 5 | .struts_alive = 6 | .duration_s = 60 | .alive_events = $e' <<<"$healthy")" "longest outage 2"
dead='[{"alive": false, "strut": 1, "t_s": 50.0}]'
expect fail board_dead_at_end "$(jq -c --argjson e "$dead" '.struts_alive_min = 5 | .struts_alive = 5 | .duration_s = 60 | .alive_events = $e' <<<"$healthy")" "5 alive at the end"
expect fail no_processes "$(jq -c 'del(.processes)' <<<"$healthy")" "no board processes"
expect fail no_progress_key "$(jq -c 'del(.progress_toward_goal_m)' <<<"$healthy")" "no progress"
expect fail stood_still "$(jq -c '.progress_toward_goal_m = 0.05' <<<"$healthy")" "not above 0.3"
expect fail went_back "$(jq -c '.progress_toward_goal_m = -2' <<<"$healthy")" "not above"
# The threshold is the caller's.
jq -c '.progress_toward_goal_m = 0.05' <<<"$healthy" >"$d/low.json"
if ! "$checker" "$d/low.json" 0.01 >/dev/null; then
  echo "FAIL threshold: 0.05 m failed a 0.01 m threshold"
  failures=$((failures + 1))
fi
if "$checker" "$d/healthy.json" 5 >/dev/null 2>&1; then
  echo "FAIL threshold: 4.2 m passed a 5 m threshold"
  failures=$((failures + 1))
fi
[ "$failures" -eq 0 ] || { echo "$failures case(s) failed"; exit 1; }
