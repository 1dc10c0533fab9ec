#!/usr/bin/env bash
# `plan` publishes what a session publishes: the post-processed path by default (JSON keys
# improved, raw_path_length_mm), A*'s path with --raw (neither key, and its length is the
# default's raw_path_length_mm); the post-processed path is never longer than A*'s; --follow
# with --follow-csv writes the follow's trace.
# Usage: plan_default_test.sh CTRGUIDE FIXTURE_ROADMAP
set -u
# shellcheck source=check_lib.sh
. "$(dirname "$0")/check_lib.sh"
num() { grep -o "\"$1\": [0-9.e+-]*" "$2" | head -1 | awk '{print $2}'; }
for i in 1 7; do
  "$bin" plan --roadmap "$rmap" --target-index $i --json >"$tmp/def.json" 2>"$tmp/err" ||
    fail "target $i: default exit $?: $(head -2 "$tmp/err")"
  "$bin" plan --roadmap "$rmap" --target-index $i --json --raw >"$tmp/raw.json" 2>"$tmp/err" ||
    fail "target $i: --raw exit $?: $(head -2 "$tmp/err")"
  grep -q '"status": "found"' "$tmp/def.json" || fail "target $i: no path"
  grep -q '"improved": ' "$tmp/def.json" || fail "target $i: default is not post-processed"
  grep -q '"improved": ' "$tmp/raw.json" && fail "target $i: --raw was post-processed"
  # Where the guidance path ends: A*'s target in a raw plan, a vertex in either.
  [ "$(num target_vertex "$tmp/raw.json")" = "$(num end_vertex "$tmp/raw.json")" ] ||
    fail "target $i: --raw ends elsewhere than A*'s target"
  [ -n "$(num end_vertex "$tmp/def.json")" ] || fail "target $i: no end_vertex"
  d=$(num path_length_mm "$tmp/def.json") r=$(num raw_path_length_mm "$tmp/def.json")
  a=$(num path_length_mm "$tmp/raw.json")
  echo "target $i: post-processed $d mm, raw $r mm, --raw $a mm"
  awk -v d="$d" -v r="$r" -v a="$a" 'BEGIN { exit !(d <= r + 1e-9 && (r - a < 1e-6 && a - r < 1e-6)) }' ||
    fail "target $i: lengths $d / $r / $a"
done
# --follow --follow-csv: the follow's trace, one row per 10 ms plus the last, ending at the
# target within the follow's 0.1 mm when the follow says reached.
"$bin" plan --roadmap "$rmap" --target-index 1 --follow --speed-mm-s 10 --json \
  --follow-csv "$tmp/follow.csv" >"$tmp/follow.json" 2>"$tmp/err" ||
  fail "--follow: exit $?: $(head -2 "$tmp/err")"
grep -q '"follow_status": "reached"' "$tmp/follow.json" || fail "--follow: not reached"
head -1 "$tmp/follow.csv" | grep -q '^t_s,setpoint_x_mm,.*,d_col_mm,d_sta_deg,safe,warm_index,phi1_mm' ||
  fail "--follow-csv: header $(head -1 "$tmp/follow.csv")"
fs=$(num follow_s "$tmp/follow.json")
awk -F, -v fs="$fs" 'NR > 1 { n++; t = $1; e = $8; if ($11 != 1) bad = 1 }
  END { exit !(n >= fs * 100 - 1 && n <= fs * 100 + 2 && e <= 0.1 && !bad) }' "$tmp/follow.csv" ||
  fail "--follow-csv: rows or last error do not match follow_s $fs"
echo "--follow-csv: $(($(wc -l <"$tmp/follow.csv") - 1)) rows for $fs s"
# plan-quality: both stages' times and the first stage's parts are reported; every task leg's
# line says which target it is, and its figures agree with each other: route_ratio is
# path_mm / tip_route_mm, the tip route is never shorter than the straight line between the
# path's ends, and no path beats the tip route (its lower bound, within F's 1 % slack).
"$bin" plan-quality --roadmap "$rmap" --queries 20 --seed 11 >"$tmp/pq.json" 2>"$tmp/err" ||
  fail "plan-quality: exit $?: $(head -2 "$tmp/err")"
for k in raw_query_ms_p95 improve_ms_p95 source_ms_p95 targets_ms_p95 search_ms_p95 expanded_p95; do
  grep -q "\"$k\": [0-9]" "$tmp/pq.json" || fail "plan-quality: no $k"
done
legs=$(grep -o '"legs": {"paths": [0-9]*' "$tmp/pq.json" | awk '{print $3}')
awk -v want="$legs" '
  function val(k,   m) { if (match($0, "\"" k "\": [-0-9.e+]*")) { m = substr($0, RSTART, RLENGTH); sub(/.*: /, "", m); return m + 0 } return -1 }
  /"target": / { n++; p = val("path_mm"); r = val("tip_route_mm"); s = val("straight_mm"); q = val("route_ratio")
    if (val("target") < 1 || r <= 0 || s > r * (1 + 1e-9) + 1e-9 || p < 0.99 * r || (q - p / r)^2 > 1e-12) { bad = 1; print "bad leg: " $0 } }
  END { exit !(n == want && n > 0 && !bad) }' "$tmp/pq.json" ||
  fail "plan-quality: legs_detail does not hold $legs consistent legs"
echo "plan-quality: $legs legs consistent"
# --heuristic-weight: reported, and a weight below 1 (not weighted A*) is bad input (exit 2).
"$bin" plan-quality --roadmap "$rmap" --queries 2 --seed 11 --heuristic-weight 1.5 >"$tmp/pqw.json" \
  2>"$tmp/err" || fail "plan-quality --heuristic-weight 1.5: exit $?: $(head -2 "$tmp/err")"
grep -q '"heuristic_weight": 1.5,' "$tmp/pqw.json" || fail "plan-quality: heuristic_weight not reported"
rc=0
"$bin" plan-quality --roadmap "$rmap" --queries 2 --heuristic-weight 0.5 >/dev/null 2>"$tmp/err" || rc=$?
[ "$rc" = 2 ] && grep -q "heuristic-weight" "$tmp/err" ||
  fail "plan-quality --heuristic-weight 0.5: expected exit 2 naming the flag, got $rc: $(head -1 "$tmp/err")"
# --queries-csv: one line per query (legs, then random), the header first; the post-processing
# budget is reported, and a negative one is bad input (exit 2).
"$bin" plan-quality --roadmap "$rmap" --queries 3 --seed 11 --improve-evaluations 50 \
  --queries-csv "$tmp/q.csv" >"$tmp/pqc.json" 2>"$tmp/err" ||
  fail "plan-quality --queries-csv: exit $?: $(head -2 "$tmp/err")"
grep -q '"improve_evaluations": 50,' "$tmp/pqc.json" || fail "plan-quality: improve_evaluations not reported"
head -1 "$tmp/q.csv" | grep -q '^set,target,path_vertices,raw_ms,improve_ms,evaluations,' ||
  fail "plan-quality --queries-csv: header: $(head -1 "$tmp/q.csv")"
csv_random=$(grep -c '^random,' "$tmp/q.csv" || true)
json_random=$(grep -o '"random": {"paths": [0-9]*' "$tmp/pqc.json" | grep -o '[0-9]*$')
[ "$csv_random" = "$json_random" ] ||
  fail "plan-quality --queries-csv: $csv_random random lines against $json_random paths in the JSON"
# No path spends more than the budget (a shortcut's walk stops at it).
awk -F, 'NR > 1 && $6 > 50 { bad = 1 } END { exit bad }' "$tmp/q.csv" ||
  fail "plan-quality --improve-evaluations 50: a path spent more"
rc=0
"$bin" plan-quality --roadmap "$rmap" --queries 2 --improve-evaluations -1 >/dev/null 2>"$tmp/err" || rc=$?
[ "$rc" = 2 ] && grep -q "improve-evaluations" "$tmp/err" ||
  fail "plan-quality --improve-evaluations -1: expected exit 2 naming the flag, got $rc: $(head -1 "$tmp/err")"
rc=0
"$bin" plan-quality --roadmap "$rmap" --queries 2 --loop-goal-attempts -1 >/dev/null 2>"$tmp/err" || rc=$?
[ "$rc" = 2 ] && grep -q "loop-goal-attempts" "$tmp/err" ||
  fail "plan-quality --loop-goal-attempts -1: expected exit 2 naming the flag, got $rc: $(head -1 "$tmp/err")"
grep -q '"loop_goal_attempts": 3,' "$tmp/pqc.json" || fail "plan-quality: loop_goal_attempts not reported"
# A CSV that cannot be written is refused before any query runs: exit 2, no JSON printed.
rc=0
"$bin" plan-quality --roadmap "$rmap" --queries 2 --queries-csv "$tmp/no/such/dir/q.csv" \
  >"$tmp/out" 2>"$tmp/err" || rc=$?
[ "$rc" = 2 ] && grep -q "queries-csv" "$tmp/err" && [ ! -s "$tmp/out" ] ||
  fail "plan-quality --queries-csv into a missing folder: expected exit 2 and no JSON, got $rc: $(head -1 "$tmp/err")"
echo "plan-quality --queries-csv: $csv_random random queries, budget kept"
finish "plan default"
