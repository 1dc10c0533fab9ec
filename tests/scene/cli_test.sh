#!/usr/bin/env bash
# End-to-end: ctrguide anatomy generate/info and ctrguide check (text, JSON, exit codes).
# Usage: cli_test.sh CTRGUIDE SOURCE_DIR
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }

"$bin" anatomy generate --preset hydrocephalus --voxel-mm 2 --out "$tmp/h.stl" > "$tmp/gen.txt"; rc=$?
check "generate exits 0" "[ $rc -eq 0 ]"
check "generate writes the STL" "[ -s '$tmp/h.stl' ]"
check "generate prints a base snippet" "grep -q 'position_mm' '$tmp/gen.txt'"
"$bin" anatomy info "$tmp/h.stl" --json > "$tmp/info.json"; rc=$?
check "info exits 0" "[ $rc -eq 0 ]"
check "info: watertight" "grep -q '\"watertight\": true' '$tmp/info.json'"
check "info: two components" "grep -q '\"components\": 2' '$tmp/info.json'"
vol=$(awk -F': ' '/volume_ml/ {gsub(/,/, "", $2); print $2}' "$tmp/info.json")
check "info: volume 80..110 mL ($vol)" "awk -v v='$vol' 'BEGIN { exit !(v > 80 && v < 110) }'"
"$bin" anatomy info "$tmp/h.stl" --units m > /dev/null 2> "$tmp/err.txt"; rc=$?
check "info: wrong units exit 2" "[ $rc -eq 2 ]"
check "info: wrong units hint" "grep -q 'units: mm' '$tmp/err.txt'"
: > "$tmp/empty.stl"
"$bin" anatomy info "$tmp/empty.stl" > /dev/null 2> "$tmp/err.txt"; rc=$?
check "info: empty file exit 2 naming it" "[ $rc -eq 2 ] && grep -q 'empty.stl: empty file' '$tmp/err.txt'"

# Fully retracted but for the VC section, tubes aligned: inside, clear of the walls, stable.
"$bin" check --phi-mm 0,0,10 --alpha-deg 0,0,0,0 --json > "$tmp/ok.json"; rc=$?
check "check exits 0" "[ $rc -eq 0 ]"
for k in d_col_mm d_sta_deg inside accepted; do check "check JSON has $k" "grep -q '\"$k\":' '$tmp/ok.json'"; done
check "short straight configuration accepted" "grep -q '\"accepted\": true' '$tmp/ok.json'"
check "short straight configuration inside" "grep -q '\"inside\": true' '$tmp/ok.json'"
# Fully extended with the FC tube turned against the VC pair: leaves the cavity.
"$bin" check --phi-mm 12.65,66.7,66.47 --alpha-deg 0,180,0,0 --json > "$tmp/bad.json"; rc=$?
check "colliding configuration exits 0" "[ $rc -eq 0 ]"
check "colliding configuration rejected" "grep -q '\"accepted\": false' '$tmp/bad.json'"
dcol=$(awk -F': ' '/"d_col_mm"/ {gsub(/,/, "", $2); print $2}' "$tmp/bad.json")
check "colliding configuration has negative d_col ($dcol)" "awk -v v='$dcol' 'BEGIN { exit !(v < 0) }'"
"$bin" check --phi-mm 1,2 --alpha-deg 0,0,0,0 > /dev/null 2>&1; rc=$?
check "wrong list length exits 2" "[ $rc -eq 2 ]"
# The configuration is checked against the scene's robot before the anatomy is built: with a
# scene whose mesh does not exist, a bad list is what gets reported, and a good one the mesh.
printf 'robot: default\nanatomy:\n  - file: no_such_mesh.stl\n    units: mm\n    role: cavity_wall\nbase: generator\n' > "$tmp/nomesh.yaml"
"$bin" check --scene "$tmp/nomesh.yaml" --phi-mm 1,2 --alpha-deg 0,0,0,0 > /dev/null 2> "$tmp/err.txt"; rc=$?
check "bad list refused before the anatomy is built" "[ $rc -eq 2 ] && grep -q -- '--phi-mm' '$tmp/err.txt' && ! grep -q no_such_mesh '$tmp/err.txt'"
"$bin" check --scene "$tmp/nomesh.yaml" --phi-mm 0,0,10 --alpha-deg 0,0,0,0 > /dev/null 2> "$tmp/err.txt"; rc=$?
check "good list, then the missing mesh" "[ $rc -eq 2 ] && grep -q no_such_mesh '$tmp/err.txt'"
"$bin" check --scene "$tmp/nope.yaml" --phi-mm 0,0,10 --alpha-deg 0,0,0,0 > /dev/null 2>&1; rc=$?
check "missing scene exits 2" "[ $rc -eq 2 ]"
"$bin" check --scene "$src/config/scenes/default.yaml" --phi-mm 0,0,10 --alpha-deg 0,0,0,0 > "$tmp/t.txt"; rc=$?
check "scene file text output" "[ $rc -eq 0 ] && grep -q '^accepted    yes' '$tmp/t.txt'"
exit $fail
