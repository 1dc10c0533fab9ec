#!/usr/bin/env bash
# End-to-end test of `ctrguide demo`, the quick start's main job, run from an empty directory
# with no project file to find by accident (CTR_SOURCE_DIR unset).
# Usage: demo_cli_test.sh CTRGUIDE OUT_DIR FIXTURE_ROADMAP [kinematics|session|cache]
#   kinematics: the kinematics part alone (ASan suite too)
#   session:    the whole job on the committed fixture roadmap with a 30 s session: log, three
#               screenshots, MP4, metrics, report; the log replays byte for byte
#   cache:      the roadmap built on first use (a small one), reused from the cache next time,
#               rebuilt when damaged
set -u
bin=$1
out=$2
fixture=$3
mode=${4:-kinematics}
rm -rf "$out"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() { (cd "$tmp" && env -u CTR_SOURCE_DIR "$bin" demo "$@") >"$tmp/stdout" 2>"$tmp/stderr"; }
json_num() { sed -n "s/.*\"$1\": \\([-0-9.e+]*\\).*/\\1/p" "$2" | head -n 1; }

if [ "$mode" = kinematics ]; then
  run --out "$out" --kinematics-only
  rc=$?
  cat "$tmp/stdout"
  [ $rc -eq 0 ] || fail "--kinematics-only: exit code $rc: $(cat "$tmp/stderr")"
  [ -s "$out/demo_shapes.csv" ] || fail "no $out/demo_shapes.csv"
  [ -s "$out/demo_summary.json" ] || fail "no $out/demo_summary.json"
  head -n 1 "$out/demo_shapes.csv" | grep -q '^config,name,point,s_m,x_m,y_m,z_m,radius_m$' ||
    fail "demo_shapes.csv header"
  configs=$(grep -c '"name":' "$out/demo_summary.json")
  [ "$configs" -ge 5 ] || fail "expected at least 5 configurations, got $configs"
  grep -q '"failures": 0' "$out/demo_summary.json" || fail "some configuration did not converge"
  grep -q '"robot": "paper-table2"' "$out/demo_summary.json" || fail "not the default robot"
  awk -F, 'NR > 1 && (NF != 8 || $4 !~ /^-?[0-9.e+-]+$/ || $5 !~ /^-?[0-9.e+-]+$/) { bad = 1 }
           END { exit bad }' "$out/demo_shapes.csv" || fail "malformed demo_shapes.csv row"
  [ ! -e "$out/session.ctrlog" ] || fail "--kinematics-only ran a session"
elif [ "$mode" = session ]; then
  # The whole job, short: 30 s of session, a 3 s time-lapse at 320x180.
  run --out "$out" --roadmap "$fixture" --seconds 30 --video-seconds 3 --size 320x180 --quiet
  rc=$?
  cat "$tmp/stdout"
  [ $rc -eq 0 ] || fail "whole job: exit code $rc: $(cat "$tmp/stderr")"
  for f in session.ctrlog screenshot_start.png screenshot_middle.png screenshot_end.png \
      session.mp4 metrics.json demo_report.json; do
    [ -s "$out/$f" ] || fail "no $out/$f"
  done
  for f in screenshot_start.png screenshot_middle.png screenshot_end.png; do
    head -c 8 "$out/$f" | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a' || fail "$f is no PNG"
  done
  head -c 12 "$out/session.mp4" | od -An -c | grep -q 'f   t   y   p' || fail "session.mp4 is no MP4"
  for k in duration_s tip_travel_m setpoint_travel_m error_integral_m_min dp_ik_mm dt_opt_ms \
      targets_reached time_per_target_s; do
    grep -q "\"$k\":" "$out/metrics.json" || fail "metrics.json lacks $k"
  done
  # The guided operator reaches the first target at 26.0 s (seed 1; the whole task: 107.4 s).
  reached=$(json_num targets_reached "$out/demo_report.json")
  [ -n "$reached" ] && [ "$reached" -ge 1 ] || fail "no target reached in 30 s (got '$reached')"
  # The metrics are those `log metrics` computes from the same log.
  "$bin" log metrics "$out/session.ctrlog" --json >"$tmp/m.json" || fail "log metrics failed"
  [ "$(json_num tip_travel_m "$tmp/m.json")" = "$(json_num tip_travel_m "$out/metrics.json")" ] ||
    fail "metrics.json and log metrics disagree on tip_travel_m"
  # The log replays byte for byte (a deterministic session).
  "$bin" replay "$out/session.ctrlog" --out "$tmp/re.ctrlog" --json >/dev/null 2>&1 ||
    fail "replay of the demo's log failed"
  cmp -s "$out/session.ctrlog" "$tmp/re.ctrlog" || fail "the replayed log differs"
else
  cache="$out/cache"
  run --out "$out" --cache "$cache" --vertices 2000 --roadmap-seed 5 --seconds 2 \
    --video-seconds 1 --size 160x90 --quiet
  rc=$?
  cat "$tmp/stdout"
  [ $rc -eq 0 ] || fail "first run: exit code $rc: $(cat "$tmp/stderr")"
  n=$(ls "$cache"/roadmap-*-2000-seed5-core.rmap 2>/dev/null | wc -l)
  [ "$n" -eq 1 ] || fail "expected one cached roadmap, found $n: $(ls "$cache")"
  ls "$cache" | grep -q '\.full\|\.tmp\|journal' && fail "the cache keeps build leftovers: $(ls "$cache")"
  grep -q '"roadmap_built": true' "$out/demo_report.json" || fail "first run did not build"
  first=$(md5sum "$cache"/roadmap-*.rmap | cut -d' ' -f1)
  run --out "$out" --cache "$cache" --vertices 2000 --roadmap-seed 5 --seconds 2 \
    --video-seconds 1 --size 160x90 --quiet
  rc=$?
  [ $rc -eq 0 ] || fail "second run: exit code $rc: $(cat "$tmp/stderr")"
  grep -q '"roadmap_built": false' "$out/demo_report.json" || fail "second run did not use the cache"
  grep -q 'roadmap: cached' "$tmp/stdout" || fail "second run does not say it used the cache"
  [ "$(md5sum "$cache"/roadmap-*.rmap | cut -d' ' -f1)" = "$first" ] || fail "the cache changed"
  # A damaged cache file is rebuilt, not used.
  f=$(ls "$cache"/roadmap-*.rmap)
  printf 'damaged' | dd of="$f" bs=1 seek=100 conv=notrunc 2>/dev/null
  run --out "$out" --cache "$cache" --vertices 2000 --roadmap-seed 5 --seconds 1 \
    --video-seconds 1 --size 160x90 --quiet
  rc=$?
  [ $rc -eq 0 ] || fail "damaged cache: exit code $rc: $(cat "$tmp/stderr")"
  grep -q '"roadmap_built": true' "$out/demo_report.json" || fail "a damaged cache file was used"
fi

# An unusable --out is bad input: exit code 2.
"$bin" demo --out /proc/version/x --kinematics-only >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "--out under a file: exit code $rc, expected 2"
"$bin" demo --seconds -1 >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "--seconds -1: exit code $rc, expected 2"

if [ $fails -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "demo checks passed ($mode)"
