#!/usr/bin/env bash
# End-to-end test of `ctrguide fk`: SPEC 1.5 D test vectors through the command line, and bad
# inputs giving exit code 2 with a one-line reason. Usage: fk_cli_test.sh CTRGUIDE SOURCE_DIR
set -u
bin=$1
src=$2
ref=$src/config/robots/reference-three-tube.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# json_value FILE KEY: the value of "KEY": ... on its line, without the trailing comma and
# without an array's brackets ("tip_m": [1, 2, 3], -> 1, 2, 3).
json_value() { sed -n "s/^ *\"$2\": \(.*\)\$/\1/p" "$1" | sed 's/,$//; s/^\[//; s/\]$//'; }

# near A B TOL: |A - B| <= TOL
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

# check_row NAME BETA ALPHA_DEG TIP_X TIP_Y TIP_Z S
check_row() {
  local out=$tmp/$1.json
  "$bin" fk --robot "$ref" --beta-mm "$2" --alpha-deg "$3" --json >"$out" 2>"$tmp/$1.err"
  local rc=$?
  [ $rc -eq 0 ] || { fail "$1: exit code $rc: $(cat "$tmp/$1.err")"; return; }
  local tip s
  tip=$(json_value "$out" tip_m)
  s=$(json_value "$out" S)
  IFS=', ' read -r x y z <<<"$tip"
  near "$x" "$4" 1e-6 && near "$y" "$5" 1e-6 && near "$z" "$6" 1e-6 ||
    fail "$1: tip ($tip) m, expected ($4, $5, $6) within 1e-6"
  awk -v a="$s" -v b="$7" 'BEGIN { d = (a - b) / b; if (d < 0) d = -d; exit !(d <= 1e-3) }' ||
    fail "$1: S $s, expected $7 within 1e-3 relative"
  for key in alpha_base_rad alpha_tip_rad d_sta_deg; do
    [ -n "$(json_value "$out" $key)" ] || fail "$1: no $key in the JSON"
  done
  grep -q '"stable": true' "$out" || fail "$1: expected \"stable\": true"
  grep -q '"converged": true' "$out" || fail "$1: expected \"converged\": true"
  echo "ok: $1: tip ($tip) m, S $s"
}

# SPEC 1.5 D, rows 1 and 3 (row 2 is an unstable equilibrium the solver rightly avoids).
check_row row1 -150,-100,-50 0,0,0 0 -0.0459697694 0.0841470985 5.2206
check_row row3 -120,-60,-30 17.188733853924695,17.188733853924695,17.188733853924695 \
  0.0144408872 -0.0466834626 0.1127438564 4.6803

# The same placement given as section extensions gives the same tip; so do its tip angles.
"$bin" fk --robot "$ref" --phi-mm 25,25,50 --alpha-deg 0,0,0 --json >"$tmp/phi.json" ||
  fail "--phi-mm: exit code $?"
[ "$(json_value "$tmp/phi.json" tip_m)" = "$(json_value "$tmp/row1.json" tip_m)" ] ||
  fail "--phi-mm 25,25,50 and --beta-mm -150,-100,-50 differ"
"$bin" fk --robot "$ref" --phi-mm 25,25,50 --alpha-deg 0,0,0 --tip-angles --json >"$tmp/tip.json" ||
  fail "--tip-angles: exit code $?"
[ "$(json_value "$tmp/tip.json" tip_m)" = "$(json_value "$tmp/row1.json" tip_m)" ] ||
  fail "--tip-angles gives another tip"
# Text output and the default robot work too.
"$bin" fk --robot "$ref" --beta-mm -150,-100,-50 --alpha-deg 0,0,0 | grep -q '^tip ' ||
  fail "text output has no tip line"
"$bin" fk --phi-mm 6,30,30 --alpha-deg 0,0,0,0 >/dev/null || fail "default robot: exit code $?"

# expect_usage NAME ARGS...: exit code 2, one line on stderr, nothing on stdout.
expect_usage() {
  local name=$1
  shift
  "$bin" fk "$@" >"$tmp/u.out" 2>"$tmp/u.err"
  local rc=$?
  if [ $rc -ne 2 ]; then
    fail "$name: exit code $rc, expected 2 ($(head -c 300 "$tmp/u.err"))"
  elif [ "$(wc -l <"$tmp/u.err")" -ne 1 ] || [ -s "$tmp/u.out" ]; then
    fail "$name: expected one line on stderr and nothing on stdout, got: $(cat "$tmp/u.err" "$tmp/u.out")"
  else
    echo "ok: $name: $(cat "$tmp/u.err")"
  fi
}
expect_usage "wrong list length" --robot "$ref" --beta-mm -150,-100 --alpha-deg 0,0,0
expect_usage "wrong alpha length" --robot "$ref" --beta-mm -150,-100,-50 --alpha-deg 0,0
expect_usage "non-number" --robot "$ref" --beta-mm -150,abc,-50 --alpha-deg 0,0,0
expect_usage "empty item" --robot "$ref" --beta-mm -150,,-50 --alpha-deg 0,0,0
expect_usage "non-finite angle" --robot "$ref" --beta-mm -150,-100,-50 --alpha-deg 0,inf,0
expect_usage "phi beyond limit" --robot "$ref" --phi-mm 25,80,50 --alpha-deg 0,0,0
expect_usage "negative phi" --robot "$ref" --phi-mm 25,-1,50 --alpha-deg 0,0,0
expect_usage "clamp beyond base" --robot "$ref" --beta-mm -150,-100,10 --alpha-deg 0,0,0
expect_usage "inner tube inside outer" --robot "$ref" --beta-mm -150,-50,-100 --alpha-deg 0,0,0
expect_usage "tube behind base" --robot "$ref" --beta-mm -300,-200,-150 --alpha-deg 0,0,0
expect_usage "missing file" --robot "$tmp/nonexistent.yaml" --beta-mm -150,-100,-50 --alpha-deg 0,0,0
printf 'tubes: [\n' >"$tmp/broken.yaml"
expect_usage "broken file" --robot "$tmp/broken.yaml" --beta-mm -150,-100,-50 --alpha-deg 0,0,0
expect_usage "both placements" --robot "$ref" --beta-mm -150,-100,-50 --phi-mm 25,25,50 --alpha-deg 0,0,0
expect_usage "no placement" --robot "$ref" --alpha-deg 0,0,0
expect_usage "no angles" --robot "$ref" --beta-mm -150,-100,-50
expect_usage "bad arc step" --robot "$ref" --beta-mm -150,-100,-50 --alpha-deg 0,0,0 --arc-step-mm 0
expect_usage "arc step not a number" --robot "$ref" --beta-mm -150,-100,-50 --alpha-deg 0,0,0 --arc-step-mm x

if [ $fails -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
echo "all fk checks passed"
