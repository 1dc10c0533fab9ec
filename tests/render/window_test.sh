#!/usr/bin/env bash
# The session window under a real X server: xvfb-run starts `ctrguide session --sim --window`,
# real X key events (xdotool) switch the mode, change the target and request a plan (checked in
# the log's events: source "ui"), F12 writes a PNG of the 3D view that must match
# `ctrguide replay LOG --at T --png` of the tick its sidecar names (the golden measure: mean SSIM
# >= 0.99, worst 16x16 tile >= 0.85), and Esc ends the session with its log.
# Skips (exit 77) only when xvfb-run or xdotool is missing or no GLX 3.3 core context can be made.
# Usage: window_test.sh CTRGUIDE SOURCE_DIR IMAGE_COMPARE
set -uo pipefail
bin=$(realpath "$1")
src=$(realpath "$2")
cmp_bin=$(realpath "$3")
for tool in xvfb-run xdotool; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool is not installed"; exit 77; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Inside the X server: drive the window, leave what happened in $tmp.
cat >"$tmp/inner.sh" <<'INNER'
set -uo pipefail
bin=$1 src=$2 tmp=$3
"$bin" session --sim --window --mode free --roadmap "$src/tests/data/default-core.rmap" \
  --seconds 120 --log "$tmp/w.ctrlog" --screenshot-dir "$tmp/shots" --json \
  >"$tmp/session.out" 2>"$tmp/session.err" &
pid=$!
echo "$pid" >"$tmp/pid"
# The window appears once the scene is built and the device armed.
wid=""
for _ in $(seq 1 600); do
  wid=$(xdotool search --onlyvisible --name '^ctrguide session$' 2>/dev/null | head -1)
  [ -n "$wid" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$wid" ]; then
  wait "$pid"; echo "rc=$?" >"$tmp/session.rc"; echo "no window" >"$tmp/nowindow"; exit 0
fi
xdotool windowfocus --sync "$wid" 2>/dev/null || xdotool windowfocus "$wid"
sleep 1.5                        # some session time in free mode first
key() { xdotool key --clearmodifiers "$1"; sleep "${2:-0.6}"; }
key m                            # free -> guided
key n                            # target 1 given up: target 2 is current
key p 3                          # a plan to target 2 (the planner runs on the session thread)
key F12 1                        # a screenshot (the path drawn)
for _ in $(seq 1 50); do ls "$tmp"/shots/*.txt >/dev/null 2>&1 && break; sleep 0.1; done
key Escape 0
wait "$pid"
echo "rc=$?" >"$tmp/session.rc"
INNER

xvfb-run -a -s "-screen 0 1280x800x24" bash "$tmp/inner.sh" "$bin" "$src" "$tmp"
xrc=$?
if [ -f "$tmp/nowindow" ]; then
  if grep -q -- "--window: no" "$tmp/session.err"; then
    echo "SKIP: $(cat "$tmp/session.err")"; exit 77
  fi
  echo "FAIL: no window appeared ($(cat "$tmp/session.rc"))"; sed 's/^/  /' "$tmp/session.err"
  exit 1
fi
fail=0
ok() { echo "ok   $*"; }
bad() { echo "FAIL $*"; fail=1; }
[ "$xrc" -eq 0 ] || bad "xvfb-run exit $xrc"
grep -q '^rc=0$' "$tmp/session.rc" && ok "Esc ended the session, exit 0" \
  || { bad "session $(cat "$tmp/session.rc")"; sed 's/^/  /' "$tmp/session.err"; }
grep -q '"window_screenshots": 1' "$tmp/session.out" && ok "one screenshot counted" \
  || bad "window_screenshots: $(grep window_ "$tmp/session.out")"

"$bin" log export "$tmp/w.ctrlog" --csv "$tmp/rec.csv" --events "$tmp/ev.csv" >/dev/null \
  || { bad "log export"; exit 1; }
# tick,kind,action,source,target,code,path_samples,text
tick_of() { awk -F, -v k="$1" -v a="$2" -v s="$3" \
  '$2==k && $3==a && $4==s {print $1; exit}' "$tmp/ev.csv"; }
t_mode=$(tick_of action switch_mode ui)
t_next=$(tick_of action next_target ui)
t_plan=$(tick_of action request_plan ui)
[ -n "$t_mode" ] && ok "M: switch_mode from the window at tick $t_mode" || bad "no switch_mode (ui) event"
[ -n "$t_next" ] && ok "N: next_target from the window at tick $t_next" || bad "no next_target (ui) event"
[ -n "$t_plan" ] && ok "P: request_plan from the window at tick $t_plan" || bad "no request_plan (ui) event"
if [ -n "$t_mode" ] && [ -n "$t_next" ] && [ -n "$t_plan" ]; then
  # Events are logged in the order applied (two keys can land in one tick on a loaded machine).
  line_of() { awk -F, -v a="$1" '$2=="action" && $3==a && $4=="ui" {print NR; exit}' "$tmp/ev.csv"; }
  l_mode=$(line_of switch_mode) l_next=$(line_of next_target) l_plan=$(line_of request_plan)
  [ "$l_mode" -lt "$l_next" ] && [ "$l_next" -lt "$l_plan" ] && ok "in the order pressed" \
    || bad "order: mode $t_mode next $t_next plan $t_plan (event lines $l_mode $l_next $l_plan)"
  # The plan answers the request at the same tick, to target 2 (index 1), and is found (code 0).
  plan=$(awk -F, -v t="$t_plan" '$1==t && $2=="plan" {print $5 "," $6 "," $7; exit}' "$tmp/ev.csv")
  case "$plan" in
    1,0,*) ok "plan found for target 2 ($plan: target, status, samples)";;
    *) bad "plan event at tick $t_plan: '$plan'"; grep -n ',plan,' "$tmp/ev.csv" | head -3;;
  esac
  gu=$(awk -F, -v t="$t_next" '$1==t && $2=="target_given_up" && $4=="ui" {print $5}' "$tmp/ev.csv")
  [ "$gu" = "0" ] && ok "target 1 given up by the window" || bad "target_given_up: '$gu'"
fi
# The records after the switch are guided (mode column), before it free.
mode_col=$(head -1 "$tmp/rec.csv" | tr ',' '\n' | grep -n '^mode$' | cut -d: -f1)
if [ -n "$mode_col" ]; then
  last_mode=$(tail -1 "$tmp/rec.csv" | cut -d, -f"$mode_col")
  first_mode=$(sed -n 2p "$tmp/rec.csv" | cut -d, -f"$mode_col")
  [ "$first_mode" = 0 ] && [ "$last_mode" = 1 ] && ok "records: free, then guided" \
    || bad "record modes: first $first_mode last $last_mode"
else
  bad "no mode column in the records CSV"
fi

# The screenshot against the off-screen render of the tick it shows.
side=$(ls "$tmp"/shots/*.png.txt 2>/dev/null | head -1)
if [ -z "$side" ]; then
  bad "F12 wrote no screenshot"
else
  png=${side%.txt}
  t=$(sed -n 's/^t_s = //p' "$side")
  size=$(sed -n 's/^size = //p' "$side")
  samples=$(sed -n 's/^samples = //p' "$side")
  "$bin" replay "$tmp/w.ctrlog" --at "$t" --png "$tmp/ref.png" --size "$size" \
    --samples "$samples" --camera overview >/dev/null 2>"$tmp/replay.err" \
    || { bad "replay --at $t"; sed 's/^/  /' "$tmp/replay.err"; }
  m=$("$cmp_bin" "$png" "$tmp/ref.png")
  rc=$?
  [ "$rc" -eq 0 ] && ok "F12 screenshot ($size, t $t s) matches replay --at: $m" \
    || bad "screenshot vs replay --at $t: $m"
  # The measure can fail: the same tick from another camera does not pass.
  "$bin" replay "$tmp/w.ctrlog" --at "$t" --png "$tmp/other.png" --size "$size" \
    --samples "$samples" --camera tip >/dev/null 2>&1
  m2=$("$cmp_bin" "$png" "$tmp/other.png")
  [ $? -eq 1 ] && ok "another camera fails the measure: $m2" || bad "tip camera passes: $m2"
fi
exit $fail
