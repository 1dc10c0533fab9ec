#!/usr/bin/env bash
# Regenerates tests/data/default-core.rmap, the fixture of tests/session/task_e2e_test.cpp: the
# largest connected component of the default scene's 200,000-vertex seed-11 roadmap
# (config/scenes/README.md, "The default scene"). About 6 minutes on 2 cores.
# The committed fixture predates the builder's goal-biased stage (docs/roadmap.md): it is still
# a valid roadmap of the default scene (same identity), but this script now builds one with the
# stage's vertices (up to 1 % of the 200,000), so a regenerated fixture differs from it.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/release/src/app/ctrguide
scripts/build.sh release ctrguide
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" roadmap build --scene default --vertices 200000 --seed 11 --out "$tmp/default-200k.rmap"
"$bin" roadmap prune "$tmp/default-200k.rmap" --out tests/data/default-core.rmap
"$bin" scene check --roadmap tests/data/default-core.rmap --samples 0
