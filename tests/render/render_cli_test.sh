#!/usr/bin/env bash
# ctrguide render / replay pictures without a display: a PNG per camera, the embedded shaders
# give the same picture from another directory, bad options exit 2, a short log becomes an MP4,
# screenshots and a PNG at a time. Usage: render_cli_test.sh CTRGUIDE SOURCE_DIR
set -uo pipefail
bin=$(realpath "$1")
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
unset DISPLAY WAYLAND_DISPLAY
fail=0
check() {  # check NAME EXPECTED_RC CMD...
  local name=$1 want=$2
  shift 2
  "$@" >"$tmp/out" 2>&1
  local rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL $name: exit $rc, expected $want"; sed 's/^/  /' "$tmp/out"; fail=1
  else
    echo "ok   $name"
  fi
}
for cam in overview tip endoscope; do
  check "render $cam" 0 "$bin" render --camera $cam --size 160x120 --png "$tmp/$cam.png"
  [ -s "$tmp/$cam.png" ] || { echo "FAIL render $cam: no PNG"; fail=1; }
done
# From another directory, shaders from the embedded copy only: the same picture.
(cd "$tmp" && CTR_ASSETS_DIR=embedded "$bin" render --size 160x120 --png "$tmp/embedded.png" >/dev/null) \
  || { echo "FAIL render with embedded shaders"; fail=1; }
cmp -s "$tmp/overview.png" "$tmp/embedded.png" && echo "ok   embedded shaders, same picture" \
  || { echo "FAIL embedded shaders give another picture"; fail=1; }
check "render --camera side" 2 "$bin" render --camera side --png "$tmp/x.png"
check "render --size 10x10" 2 "$bin" render --size 10x10 --png "$tmp/x.png"
check "render --size abc" 2 "$bin" render --size abc --png "$tmp/x.png"
check "render without --png" 2 "$bin" render
check "render --phi-mm only" 2 "$bin" render --phi-mm 1,2,3 --png "$tmp/x.png"
check "render --target-index 99" 2 "$bin" render --target-index 99 --png "$tmp/x.png"
check "render into a missing dir" 1 "$bin" render --size 160x120 --png "$tmp/no/such/dir/x.png"

log="$tmp/s.ctrlog"
check "session 1 s" 0 "$bin" session --sim --deterministic --operator free --seed 2 --seconds 1 \
  --log "$log" --quiet
check "replay --video" 0 "$bin" replay "$log" --video "$tmp/s.mp4" --size 320x240 --quiet
[ -s "$tmp/s.mp4" ] || { echo "FAIL replay --video: no MP4"; fail=1; }
check "replay --screenshots" 0 "$bin" replay "$log" --screenshots "$tmp/shots" --every 0.5 \
  --size 160x120 --camera tip
n=$(ls "$tmp/shots" 2>/dev/null | wc -l)
[ "$n" -eq 2 ] || { echo "FAIL replay --screenshots: $n files, expected 2 (t 0, 0.5 s)"; fail=1; }
check "replay --at --png" 0 "$bin" replay "$log" --at 0.5 --png "$tmp/at.png" --size 160x120
check "replay --at outside" 2 "$bin" replay "$log" --at 5 --png "$tmp/at.png"
check "replay --png without --at" 2 "$bin" replay "$log" --png "$tmp/at.png"
check "replay --video with --out" 2 "$bin" replay "$log" --video "$tmp/v.mp4" --out "$tmp/o.ctrlog"
check "replay --fps 0" 2 "$bin" replay "$log" --video "$tmp/v.mp4" --fps 0
exit $fail
