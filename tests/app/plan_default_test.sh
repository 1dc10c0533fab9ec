#!/usr/bin/env bash
# `plan` publishes what a session publishes: the post-processed path by default (JSON keys
# improved, raw_path_length_mm), A*'s path with --raw (neither key, and its length is the
# default's raw_path_length_mm); the post-processed path is never longer than A*'s.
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
  d=$(num path_length_mm "$tmp/def.json") r=$(num raw_path_length_mm "$tmp/def.json")
  a=$(num path_length_mm "$tmp/raw.json")
  echo "target $i: post-processed $d mm, raw $r mm, --raw $a mm"
  awk -v d="$d" -v r="$r" -v a="$a" 'BEGIN { exit !(d <= r + 1e-9 && (r - a < 1e-6 && a - r < 1e-6)) }' ||
    fail "target $i: lengths $d / $r / $a"
done
finish "plan default"
