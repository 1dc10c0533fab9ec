#!/usr/bin/env bash
# Quick start: install, build, and run the main job on the embedded default scene: the kinematics
# of the robot, the scene's roadmap (built on first use, ~1.5-7 min on 2 cores, and cached in
# out/cache), a deterministic guided session by the simulated operator, its screenshots and
# video, and the metrics, all in out/demo/ (README "Quick start").
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release ctrguide
mkdir -p out
build/release/src/app/ctrguide demo --out out/demo --cache out/cache
