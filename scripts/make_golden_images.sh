#!/usr/bin/env bash
# Regenerates the renderer's golden images (tests/data/render/*.png) with ctrguide, exactly the
# frames tests/render/render_golden_test.cpp draws: the default scene's start configuration from
# the three cameras, and a frame of a 1.5 s deterministic guided session (fixture roadmap).
# Usage: scripts/make_golden_images.sh [path/to/ctrguide]   (default: build/release's)
# Then run the test (it must pass) and look at the pictures before committing them.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/src/app/ctrguide}
out=tests/data/render
size=320x240
mkdir -p "$out"
for cam in overview tip endoscope; do
  "$bin" render --camera "$cam" --size "$size" --target-index 1 --png "$out/start_$cam.png"
done
log=$(mktemp --suffix=.ctrlog)
trap 'rm -f "$log"' EXIT
"$bin" session --sim --deterministic --mode guided --operator guided \
  --roadmap tests/data/default-core.rmap --seed 3 --seconds 1.5 --log "$log" --quiet >/dev/null
"$bin" replay "$log" --at 1.2 --camera tip --size "$size" --png "$out/session_tip_1.2s.png"
