#!/usr/bin/env bash
# `scene check --legs --json` end to end on the fixture roadmap: the JSON key `legs` holds one
# object per target with the keys scripts read (straight_mm, outside_fraction, free_reached,
# free_s, guided_s, path_mm), every leg's times within --leg-seconds, fractions in [0, 1].
# Usage: scene_legs_test.sh CTRGUIDE FIXTURE_ROADMAP
set -u
# shellcheck source=check_lib.sh
. "$(dirname "$0")/check_lib.sh"
"$bin" scene check --roadmap "$rmap" --samples 0 --diagnose-samples 0 --legs --leg-seconds 20 \
  --json >"$tmp/legs.json" 2>"$tmp/err.txt"
rc=$?
[ $rc -le 1 ] || fail "exit $rc: $(head -3 "$tmp/err.txt")"
targets=$(grep -c '"target_mm"' "$tmp/legs.json")
[ "$targets" -ge 1 ] || fail "no targets in the JSON"
grep -q '"legs": \[' "$tmp/legs.json" || fail "no key legs"
for key in straight_mm outside_fraction free_reached free_s guided_reached guided_s path_mm; do
  n=$(grep -o "\"$key\": " "$tmp/legs.json" | wc -l)
  [ "$n" -eq "$targets" ] || fail "$key: $n legs, $targets targets"
done
# Times within the limit; fractions in [0, 1].
awk -v lim=20 '
  /"free_s"/ { if (match($0, /"free_s": [0-9.e+-]+/)) { v = substr($0, RSTART + 10, RLENGTH - 10) + 0;
                 if (v <= 0 || v > lim + 1e-6) { print "free_s " v; bad = 1 } } }
  /"guided_s"/ { if (match($0, /"guided_s": [0-9.e+-]+/)) { v = substr($0, RSTART + 12, RLENGTH - 12) + 0;
                 if (v <= 0 || v > lim + 1e-6) { print "guided_s " v; bad = 1 } } }
  /"outside_fraction"/ { if (match($0, /"outside_fraction": [0-9.e+-]+/)) { v = substr($0, RSTART + 20, RLENGTH - 20) + 0;
                 if (v < 0 || v > 1) { print "outside_fraction " v; bad = 1 } } }
  END { exit bad }' "$tmp/legs.json" || fail "a leg's value out of range"
if [ $fails -ne 0 ]; then
  cat "$tmp/legs.json"
  exit 1
fi
echo "scene check --legs: $targets legs, every key present"
