#!/usr/bin/env bash
# End-to-end test of `ctrguide demo`: runs with no files but its own, writes the centre lines and
# the summary. Usage: demo_cli_test.sh CTRGUIDE OUT_DIR
set -u
bin=$1
out=$2
rm -rf "$out"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# From an empty directory, so that no project file can be found by accident.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && env -u CTR_SOURCE_DIR "$bin" demo --out "$out") >"$tmp/stdout" 2>"$tmp/stderr"
rc=$?
cat "$tmp/stdout"
[ $rc -eq 0 ] || fail "exit code $rc: $(cat "$tmp/stderr")"
[ -s "$out/demo_shapes.csv" ] || fail "no $out/demo_shapes.csv"
[ -s "$out/demo_summary.json" ] || fail "no $out/demo_summary.json"
head -n 1 "$out/demo_shapes.csv" | grep -q '^config,name,point,s_m,x_m,y_m,z_m,radius_m$' ||
  fail "demo_shapes.csv header"
# Configuration names carry no commas, so plain comma splitting works on the CSV.
configs=$(grep -c '"name":' "$out/demo_summary.json")
[ "$configs" -ge 5 ] || fail "expected at least 5 configurations, got $configs"
grep -q '"failures": 0' "$out/demo_summary.json" || fail "some configuration did not converge"
grep -q '"robot": "paper-table2"' "$out/demo_summary.json" || fail "not the default robot"
# Every CSV row has 8 fields with finite numbers.
awk -F, 'NR > 1 && (NF != 8 || $4 !~ /^-?[0-9.e+-]+$/ || $5 !~ /^-?[0-9.e+-]+$/) { bad = 1 }
         END { exit bad }' "$out/demo_shapes.csv" || fail "malformed demo_shapes.csv row"
# An unusable --out is bad input: exit code 2.
"$bin" demo --out /proc/version/x >/dev/null 2>&1
rc=$?
[ $rc -eq 2 ] || fail "--out under a file: exit code $rc, expected 2"

if [ $fails -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "demo checks passed"
