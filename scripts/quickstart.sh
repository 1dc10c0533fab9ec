#!/usr/bin/env bash
# Quick start: install, build, and run the main job on the embedded default scene.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release ctrguide
mkdir -p out
build/release/src/app/ctrguide demo --out out/demo
