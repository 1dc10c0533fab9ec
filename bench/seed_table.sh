#!/usr/bin/env bash
# The seed table of docs/roadmap.md ("The task must not depend on a lucky seed"): 200k roadmaps
# of seeds 1-5 (the demo's size), then which targets are covered (>= 20 vertices within 1 mm)
# and which the start reaches (`plan --target-index I` from the retracted start).
# Usage: bench/seed_table.sh SCENE|default OUTDIR [seeds...]   (ctrguide from build/release, or
# $CTRGUIDE; more `roadmap build` flags in $CTR_BUILD_FLAGS, e.g. --no-bridges). A roadmap already
# in OUTDIR is reused (the build column then times the check).
set -euo pipefail
scene=$1 out=$2
shift 2
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3 4 5)
exe=${CTRGUIDE:-build/release/src/app/ctrguide}
mkdir -p "$out"
scene_args=()
[ "$scene" != default ] && scene_args=(--scene "$scene")
echo "| scene | seed | build | covered | the start reaches | covered but not reached |"
echo "|---|---|---|---|---|---|"
for s in "${seeds[@]}"; do
  r=$out/seed$s.rmap
  t0=$(date +%s)
  # An existing roadmap of the same build is kept (the builder checks its hashes).
  # shellcheck disable=SC2086
  "$exe" roadmap build "${scene_args[@]}" --out "$r" --vertices 200000 --seed "$s" ${CTR_BUILD_FLAGS:-} \
    >>"$out/seed$s.build.log" 2>&1
  t1=$(date +%s)
  "$exe" scene check "${scene_args[@]}" --roadmap "$r" --samples 0 --diagnose-samples 0 --json \
    >"$out/seed$s.check.json" 2>/dev/null || true
  covered=() reached=() missed=()
  n=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['targets']))" \
        "$out/seed$s.check.json")
  for i in $(seq 1 "$n"); do
    near=$(python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['targets'][int(sys.argv[2])-1]; print(t['candidates'])" "$out/seed$s.check.json" "$i")
    st=$("$exe" plan "${scene_args[@]}" --roadmap "$r" --target-index "$i" --json 2>/dev/null |
         python3 -c "import json,sys; print(json.load(sys.stdin).get('status','?'))" || echo error)
    [ "$near" -ge 20 ] && covered+=("$i")
    if [ "$st" = found ]; then reached+=("$i"); elif [ "$near" -ge 20 ]; then missed+=("$i"); fi
  done
  join() { local IFS=,; echo "${*:-none}" | sed 's/,/, /g'; }
  echo "| $(basename "$scene" .yaml) | $s | $((t1 - t0)) s | ${#covered[@]} of $n | $(join "${reached[@]}") | $(join "${missed[@]}") |"
done
