#!/usr/bin/env bash
# The follow table of docs/roadmap.md ("Bridges"): on the seed table's roadmaps
# (bench/seed_table.sh's OUTDIR/seedN.rmap), plan from the scene's start to every target and
# follow the path headless (`plan --follow --speed-mm-s 10`: the IK and the rate-limited robot
# on a simulated clock); one row per seed: paths found, followed to the target (within 0.1 mm),
# the smallest d_col on the way, the targets found but not followed.
# Usage: bench/follow_table.sh SCENE|default OUTDIR [seeds...]   (ctrguide from build/release,
# or $CTRGUIDE)
set -euo pipefail
scene=$1 out=$2
shift 2
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3 4 5)
exe=${CTRGUIDE:-build/release/src/app/ctrguide}
scene_args=()
[ "$scene" != default ] && scene_args=(--scene "$scene")
echo "| seed | paths found | followed to the target | min d_col [mm] | found, not followed |"
echo "|---|---|---|---|---|"
for s in "${seeds[@]}"; do
  r=$out/seed$s.rmap
  [ -f "$r" ] || { echo "$r: missing (run bench/seed_table.sh first)" >&2; exit 2; }
  n=$("$exe" scene check "${scene_args[@]}" --roadmap "$r" --samples 0 --diagnose-samples 0 \
        --json 2>/dev/null | python3 -c "import json,sys; print(len(json.load(sys.stdin)['targets']))")
  for t in $(seq 1 "$n"); do
    "$exe" plan "${scene_args[@]}" --roadmap "$r" --target-index "$t" --follow --speed-mm-s 10 \
      --json >"$out/seed$s.follow$t.json" 2>/dev/null || true
  done
  python3 - "$out" "$s" "$n" <<'PY'
import json, sys
out, s, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
found = followed = 0
missed, dcol = [], []
for t in range(1, n + 1):
    d = json.load(open(f"{out}/seed{s}.follow{t}.json"))
    if d["status"] != "found":
        continue
    found += 1
    if d.get("follow_status") == "reached":
        followed += 1
    else:
        missed.append(str(t))
    dcol.append(d.get("min_d_col_mm") or 0.0)
print(f"| {s} | {found} | {followed} | {min(dcol) if dcol else float('nan'):.2f} | "
      f"{', '.join(missed) or 'none'} |")
PY
done
