#!/usr/bin/env bash
# `flatnav campaign` end to end on a small sample: every trip of both controllers arrives (exit 0), the
# summary JSON has each controller's figures, the picture has a histogram per figure with both
# controllers, and bad input exits 2 with one line.
#   campaign_test.sh FLATNAV_BINARY WORK_DIR
set -euo pipefail
flatnav=$1
dir=$2
rm -rf "$dir"
"$flatnav" campaign --trips 8 --controllers cascaded,lqr --rooms 1 --jobs 2 --out-dir "$dir" >"$dir.out" 2>"$dir.err" || {
  echo "campaign failed:"; cat "$dir.out" "$dir.err"; exit 1; }
json=$(cat "$dir/campaign.json")
for key in '"trips_per_controller": 8' '"cascaded": {' '"lqr": {' '"falls": 0' '"unpushed_tracking_error_cm"' \
           '"pushed_share_within_emergency_limit"' '"replan_ms"' '"near_misses_under_5cm"'; do
  grep -qF -- "$key" <<<"$json" || { echo "campaign.json lacks $key: $json"; exit 1; }
done
svg=$(cat "$dir/campaign.svg")
for part in '<svg' 'executed minus planned lean' 'tracking error' 're-plan wall time' 'trip duration' '>cascaded<' '>lqr<'; do
  grep -qF -- "$part" <<<"$svg" || { echo "campaign.svg lacks $part"; exit 1; }
done
"$flatnav" campaign --help | grep -q -- "--controllers" || { echo "--help does not list the options"; exit 1; }
for bad in "--trips 0" "--trips abc" "--trips 2200000" "--jobs 0" "--controllers pid" "--map /nonexistent.yaml" "--rooms -1" \
           "--rooms 2147483647"; do
  set +e
  "$flatnav" campaign $bad --out-dir "$dir/bad" >/dev/null 2>"$dir.bad"
  code=$?
  set -e
  [ "$code" -eq 2 ] || { echo "$bad: exit $code, not 2"; exit 1; }
  [ "$(wc -l <"$dir.bad")" -eq 1 ] || { echo "$bad: not one line:"; cat "$dir.bad"; exit 1; }
  [ ! -e "$dir/bad" ] || { echo "$bad: wrote $dir/bad"; exit 1; }
done
echo "campaign: ok"
