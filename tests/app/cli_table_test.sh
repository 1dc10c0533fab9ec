#!/usr/bin/env bash
# Bad input from the command line, table-driven: every sub-command with missing, malformed,
# out-of-range and contradictory arguments must exit 2 with a one-line reason on stderr, dump
# no core and leave no (partial) output file behind. Then failures that stop safely, end to end:
# a session whose log writer fails (injected, and a file-size limit as a full disk) ends with
# exit 1, one line, and a log that reads back cleanly.
# Usage: cli_table_test.sh CTRGUIDE SOURCE_DIR
set -u
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
ulimit -c 0
fails=0
cases=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

printf 'device:\n  host_force_limt_N: 2\n' >typo.yaml
printf 'loop:\n  sched_fifo: maybe\n' >badtype.yaml
printf 'solid x\nendsolid x\n' >empty.stl

# expect2 "ARGS" [OUTPUT_FILE]: exit code 2, exactly one non-empty stderr line, no core, no
# OUTPUT_FILE (nor a temporary beside it).
expect2() {
  local args=$1 out=${2:-}
  cases=$((cases + 1))
  rm -f core core.* "$tmp"/out.* 2>/dev/null
  # shellcheck disable=SC2086
  eval "\"$bin\" $args" >stdout.txt 2>stderr.txt </dev/null
  local rc=$?
  local lines
  lines=$(grep -c . stderr.txt)
  [ $rc -eq 2 ] || fail "[$args] exit $rc, expected 2: $(head -3 stderr.txt)"
  [ "$lines" -eq 1 ] || fail "[$args] $lines stderr lines, expected 1: $(head -5 stderr.txt)"
  ls core core.* >/dev/null 2>&1 && fail "[$args] dumped core"
  if [ -n "$out" ] && ls "$out"* >/dev/null 2>&1; then fail "[$args] left $(ls "$out"*)"; fi
}

# --- the root
expect2 ""
expect2 "no-such-command"
expect2 "--no-such-flag"
# --- demo
expect2 "demo --robot $tmp/missing.yaml --out $tmp/out.demo" "$tmp/out.demo"
expect2 "demo --robot $tmp/typo.yaml --out $tmp/out.demo" "$tmp/out.demo"
expect2 "demo --bogus"
# --- fk
expect2 "fk"
expect2 "fk --beta-mm x,y,z,w --alpha-deg 0,0,0,0"
expect2 "fk --beta-mm 1,2 --alpha-deg 0,0,0,0"
expect2 "fk --beta-mm -100,-90,-80,-70 --phi-mm 1,2,3 --alpha-deg 0,0,0,0"
expect2 "fk --phi-mm 10,10,10 --alpha-deg 0,0,0,0 --arc-step-mm -1"
expect2 "fk --phi-mm 10,10,10 --alpha-deg 0,0,0,0 --robot $tmp/missing.yaml"
# --- check
expect2 "check --scene $tmp/missing.yaml --phi-mm 10,10,10 --alpha-deg 0,0,0,0"
expect2 "check --phi-mm ten --alpha-deg 0,0,0,0"
expect2 "check --beta-mm -100,-90,-80,-70 --phi-mm 1,2,3 --alpha-deg 0,0,0,0"
# --- anatomy
expect2 "anatomy"
expect2 "anatomy info"
expect2 "anatomy info $tmp/empty.stl --units furlong"
expect2 "anatomy generate --preset giant --out $tmp/out.stl" "$tmp/out.stl"
expect2 "anatomy generate --voxel-mm -1 --out $tmp/out.stl" "$tmp/out.stl"
expect2 "anatomy generate --voxel-mm abc --out $tmp/out.stl" "$tmp/out.stl"
expect2 "anatomy generate --enlargement 9 --out $tmp/out.stl" "$tmp/out.stl"
expect2 "anatomy generate --preset normal --enlargement 2 --out $tmp/out.stl" "$tmp/out.stl"
expect2 "anatomy generate --septum open --out $tmp/out.stl" "$tmp/out.stl"
expect2 "anatomy generate --septum fenestrated --right-only --out $tmp/out.stl" "$tmp/out.stl"
# --- scene check
expect2 "scene"
expect2 "scene check --scene $tmp/missing.yaml --samples 0"
expect2 "scene check --roadmap $tmp/missing.rmap --samples 0"
expect2 "scene check --target-radius-mm -1 --samples 0"
expect2 "scene check --samples -5"
expect2 "scene check --suggest-targets 13 --samples 0"
expect2 "scene check --suggest-route 13 --samples 0"
expect2 "scene check --suggest-route 13 --suggest-targets 13 --roadmap $src/tests/data/default-core.rmap --samples 0"
expect2 "scene check --legs --samples 0"
expect2 "scene check --legs --leg-seconds 0 --roadmap $src/tests/data/default-core.rmap --samples 0"
expect2 "scene check --legs --operator -1 --roadmap $src/tests/data/default-core.rmap --samples 0"
# --- plan
expect2 "plan --target-index 1"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 1" "$tmp/out.csv"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 1 --target-mm 1,2,3"
expect2 "plan --roadmap $tmp/missing.rmap"
expect2 "plan --roadmap $tmp/missing.rmap --target-mm 1,2"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 99 --csv $tmp/out.csv" "$tmp/out.csv"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 1 --weight 0.5"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 1 --heuristic magic"
expect2 "plan --roadmap $src/tests/data/default-core.rmap --target-index 1 --raw --post-process"
expect2 "plan --roadmap $src/tests/data/default-core.rmap --target-index 1 --follow-csv x.csv"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 1 --from-phi-mm 1,2,3"
expect2 "plan --roadmap $tmp/missing.rmap --target-index 1 --speed-mm-s 0 --follow"
# --- ik
expect2 "ik --target-mm 1,2"
expect2 "ik --target-mm 1,2,3 --target-index 0"
expect2 "ik --target-mm 1,2,3 --time-ms -5"
expect2 "ik --target-index 99999"
# One numbering of task targets for every command (1..N): 0 names none, and says so.
for c in "ik --target-index 0" "plan --roadmap $src/tests/data/default-core.rmap --target-index 0" \
  "render --target-index 0 --png $tmp/out.png"; do
  expect2 "$c" "$tmp/out.png"
  grep -q "targets are numbered 1\.\.13" stderr.txt || fail "[$c] $(cat stderr.txt)"
done
# --- roadmap
expect2 "roadmap"
expect2 "roadmap build"
expect2 "roadmap build --scene synthetic --out $tmp/out.rmap --gamma abc" "$tmp/out.rmap"
expect2 "roadmap build --scene synthetic --out $tmp/out.rmap --gamma 1.5" "$tmp/out.rmap"
expect2 "roadmap build --scene synthetic --out $tmp/out.rmap --k-e -1" "$tmp/out.rmap"
expect2 "roadmap info"
# --- haptics, device-sim, log
expect2 "haptics"
expect2 "haptics --sim --keyboard"
expect2 "haptics --sim --fault smash --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "haptics --sim --config $tmp/typo.yaml --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "haptics --sim --config $tmp/badtype.yaml --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "haptics --sim --seconds abc"
expect2 "device-sim --rate-hz 5"
expect2 "device-sim --protocol one"
expect2 "device-sim --intent fly"
expect2 "log"
expect2 "log info"
expect2 "log export $tmp/x.ctrlog" "$tmp/out.csv"
# --- session, replay, log metrics, study
expect2 "session"
expect2 "session --sim --keyboard"
expect2 "session --deterministic --keyboard"
expect2 "session --sim --deterministic --window --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --keyboard --window --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --mode fly --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --operator robot --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --operator guided --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --mode guided --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --roadmap $tmp/missing.rmap --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --haptics $tmp/typo.yaml --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "session --sim --deterministic --seconds -1 --log $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "replay"
expect2 "replay $tmp/missing.ctrlog --out $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "replay $tmp/typo.yaml --out $tmp/out.ctrlog" "$tmp/out.ctrlog"
expect2 "replay $tmp/typo.yaml --speed 3"
expect2 "log metrics"
expect2 "log metrics $tmp/missing.ctrlog"
expect2 "log metrics $tmp/typo.yaml"
expect2 "study"
expect2 "study --roadmap $tmp/missing.rmap --out $tmp/out.study" "$tmp/out.study"
expect2 "study --roadmap $tmp/missing.rmap --operators 1 --out $tmp/out.study" "$tmp/out.study"
# Sub-commands added later (plan, scene, session ...) are in --help: each must refuse a bogus
# flag with exit 2 and one line.
for c in $("$bin" --help 2>/dev/null | awk '/^Subcommands:/ {on = 1; next} on && NF {print $1}'); do
  expect2 "$c --no-such-flag-xyz"
done

# --- failures that stop safely: exit 1, one line, the log valid up to its last block
session() {  # session NAME ENV... : runs a 3 s simulated session writing NAME.ctrlog
  local name=$1
  shift
  env "$@" "$bin" haptics --sim --no-fifo --seconds 3 --log "$tmp/$name.ctrlog" \
    >"$name.out" 2>"$name.err" </dev/null
}
check_failed_session() {  # NAME RC WHAT
  local name=$1 rc=$2 what=$3
  cases=$((cases + 1))
  [ "$rc" -eq 1 ] || fail "$name: exit $rc, expected 1: $(head -3 "$name.err")"
  [ "$(grep -c . "$name.err")" -eq 1 ] || fail "$name: stderr not one line: $(cat "$name.err")"
  grep -q "$what" "$name.err" || fail "$name: reason lacks '$what': $(cat "$name.err")"
  "$bin" log info "$tmp/$name.ctrlog" >"$name.info" 2>&1 ||
    fail "$name: log does not read back cleanly: $(cat "$name.info")"
}
if [ -e /dev/ptmx ]; then
  session injected CTR_FAIL_POINTS=haptics.log_writer
  check_failed_session injected $? "session log writer failed: injected failure"
  # A full disk: the file-size limit (SIGXFSZ ignored, so write() fails with EFBIG).
  (trap '' XFSZ; ulimit -f 64; session diskfull)
  check_failed_session diskfull $? "session log writer failed"
  session simdev CTR_FAIL_POINTS=haptics.sim_device
  rc=$?
  cases=$((cases + 1))
  [ $rc -eq 1 ] && grep -q "simulated device thread failed" simdev.err ||
    fail "simdev: exit $rc: $(cat simdev.err)"
fi

echo "$cases cases, $fails failures"
[ $fails -eq 0 ]
