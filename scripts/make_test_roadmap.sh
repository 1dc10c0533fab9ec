#!/usr/bin/env bash
# Regenerates tests/data/default-core.rmap, the fixture of tests/session/task_e2e_test.cpp: the
# largest connected component of the default scene's 80,000-vertex seed-12 roadmap
# (config/scenes/README.md, "The default scene"): 45,421 vertices, 7.1 MB, every target covered
# and visitable in order. About 20 s on 2 cores (plus the build). Why 80k and seed 12: the
# smallest size at which the guided operator's session (tests/session/session_e2e_test.cpp)
# reaches all 13 targets on seeds 12, 13 and 14 alike; 50k seed 11 covers targets 12 and 13
# with 2-3 vertices and the IK stops at the wall, 100k seed 11 reaches 12 of 13 (the README).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/src/app/ctrguide
scripts/build.sh release ctrguide
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" roadmap build --scene default --vertices 80000 --seed 12 --out "$tmp/default-80k.rmap"
"$bin" roadmap prune "$tmp/default-80k.rmap" --out tests/data/default-core.rmap
"$bin" scene check --roadmap tests/data/default-core.rmap --samples 0
