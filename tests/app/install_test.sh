#!/usr/bin/env bash
# The installed ctrguide stands alone: `cmake --install` into a temporary prefix, then, from a
# directory outside the source tree with CTR_SOURCE_DIR, CTR_ASSETS_DIR and DISPLAY unset, the
# installed binary runs demo, a deterministic simulated session, its replay and a render, and
# their outputs are checked. Every run is traced (strace, file syscalls: open, stat, access,
# exec, ...): one touching a path under the source or build tree fails the test, so nothing here
# works only because the checkout is still on this machine. The render must read the installed
# shaders (not fall back to the embedded copy) and draw the picture the build-tree binary draws.
# Without a usable strace the other checks still run and the test reports itself skipped (77).
# Usage: install_test.sh CMAKE BUILD_DIR SOURCE_DIR BUILD_CTRGUIDE EXPECT_MPI(0|1)
set -uo pipefail
cmake=$1
build=$2
src=$(realpath "$3")
build_real=$(realpath "$2")
# The paths a run must not name: the source and build trees, as given and resolved.
watched=()
for d in "$3" "$src" "$2" "$build_real"; do
  watched+=(-e "\"${d%/}/" -e "\"${d%/}\"")
done
build_bin=$(realpath "$4")
expect_mpi=$5

tmp=$(mktemp -d /tmp/ctrguide-install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
case "$tmp/" in "$src"/*)
  echo "FAIL: the temporary directory $tmp is inside the source tree $src"; exit 1 ;;
esac
prefix=$tmp/prefix
work=$tmp/work
mkdir -p "$work"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok   $*"; }

# 1. Install (only the runtime component exists: tests and benchmarks are not installed).
if ! "$cmake" --install "$build" --prefix "$prefix" --component runtime >"$tmp/install.log" 2>&1;
then
  cat "$tmp/install.log"
  echo "FAIL: cmake --install"
  exit 1
fi
bin=$prefix/bin/ctrguide
share=$prefix/share/ctrguide
for f in "$bin" "$share/config/robots/paper-table2.yaml" "$share/config/scenes/default.yaml" \
  "$share/config/haptics/default.yaml" "$share/assets/shaders/mesh.vert" \
  "$share/assets/shaders/text.frag"; do
  [ -s "$f" ] || fail "not installed: ${f#"$prefix"/}"
done
[ -x "$bin" ] || { echo "FAIL: no executable $bin"; exit 1; }
if [ "$expect_mpi" = 1 ]; then
  if [ -x "$prefix/bin/ctrguide-mpi" ]; then ok "ctrguide-mpi installed"; else fail "ctrguide-mpi not installed"; fi
fi
for f in "$share"/config/scenes/spl-*; do
  [ -e "$f" ] && fail "SPL scene installed (its meshes are not part of the project): ${f##*/}"
done
# The installed files are the source tree's.
for f in config/robots/paper-table2.yaml config/haptics/default.yaml assets/shaders/mesh.frag; do
  cmp -s "$src/$f" "$share/$f" || fail "installed $f differs from the source tree's"
done

# 2. A tracer that sees every file syscall, if this machine allows one.
tracer=()
for t in "strace -f -qq --seccomp-bpf -e trace=%file -e signal=none" \
  "strace -f -qq -e trace=%file -e signal=none"; do
  read -r -a try <<<"$t"
  if command -v strace >/dev/null 2>&1 && "${try[@]}" -o /dev/null true 2>/dev/null; then
    tracer=("${try[@]}")
    break
  fi
done
if [ ${#tracer[@]} -eq 0 ]; then
  echo "note: strace is missing or cannot trace here (scripts/setup.sh installs it):"
  echo "      the source-tree check is not done"
fi

n=0
run() {  # run NAME CMD...: in $work, with neither the source tree's variables nor a display
  local name=$1
  shift
  n=$((n + 1))
  local trace=$tmp/trace.$n
  local -a pre=()
  [ ${#tracer[@]} -gt 0 ] && pre=("${tracer[@]}" -o "$trace")
  (cd "$work" && env -u CTR_SOURCE_DIR -u CTR_ASSETS_DIR -u DISPLAY -u WAYLAND_DISPLAY \
    "${pre[@]}" "$@") >"$tmp/out.$n" 2>"$tmp/err.$n"
  local rc=$?
  if [ $rc -ne 0 ]; then
    fail "$name: exit $rc"
    sed 's/^/  /' "$tmp/err.$n" | tail -20
  else
    ok "$name"
  fi
  if [ ${#tracer[@]} -gt 0 ]; then
    if grep -F "${watched[@]}" "$trace" >"$tmp/hits.$n"; then
      fail "$name touched the source or build tree:"
      head -5 "$tmp/hits.$n" | sed 's/^/  /'
    fi
  fi
  last_out=$tmp/out.$n
  last_trace=$trace
}

# 3. The commands.
# The demo (the quick start's job) in its short form where it has one (a small roadmap built for
# a cache in the working directory, a 2 s session, a 1 s video): all of it from the install.
demo=(demo --out demo)
if "$bin" demo --help 2>/dev/null | grep -q -- '--vertices'; then
  demo+=(--cache cache --vertices 2000 --roadmap-seed 5 --seconds 2 --video-seconds 1
    --size 160x90 --quiet)
fi
run "${demo[*]}" "$bin" "${demo[@]}"
written=$(find "$work/demo" -type f -size +0 2>/dev/null | wc -l)
[ "$written" -ge 1 ] || fail "demo wrote no file under --out"
for j in "$work"/demo/*.json; do
  [ -e "$j" ] || continue
  head -c 1 "$j" | grep -q '{' || fail "demo: $(basename "$j") is not a JSON object"
done

log=$work/s.ctrlog
run "session --sim --deterministic" "$bin" session --sim --deterministic --operator free \
  --seed 2 --seconds 1 --log s.ctrlog --json
[ -s "$log" ] || fail "session wrote no log"
grep -q '"targets": 13' "$last_out" || fail "session: not the embedded default scene's 13 targets"

run "replay --json" "$bin" replay s.ctrlog --out s2.ctrlog --json
grep -q '"deterministic": true' "$last_out" || fail "replay: the log is not deterministic"
grep -q '"identical": true' "$last_out" || fail "replay: outputs differ from the log"
grep -q '"byte_identical": true' "$last_out" || fail "replay: the replayed log is not byte-identical"
cmp -s "$log" "$work/s2.ctrlog" || fail "replay: s2.ctrlog differs from s.ctrlog"

run "render --png" "$bin" render --size 160x120 --png r.png
[ "$(head -c 8 "$work/r.png" 2>/dev/null | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
  fail "render: r.png is not a PNG"
if [ ${#tracer[@]} -gt 0 ]; then
  if grep -q 'share/ctrguide/assets/shaders/mesh.vert", O_RDONLY[^=]*= [0-9]' "$last_trace"; then
    ok "render read the installed shaders"
  else
    fail "render did not read $share/assets/shaders/mesh.vert"
  fi
fi
# The build-tree binary (source-tree shaders) draws the same picture.
(cd "$work" && env -u DISPLAY -u WAYLAND_DISPLAY "$build_bin" render --size 160x120 \
  --png ref.png >/dev/null 2>&1)
if cmp -s "$work/r.png" "$work/ref.png"; then
  ok "same picture as the build tree's ctrguide"
else
  fail "the installed render differs from the build tree's"
fi

if [ "$expect_mpi" = 1 ]; then
  run "ctrguide-mpi --help" "$prefix/bin/ctrguide-mpi" --help
  grep -q 'ctrguide-mpi' "$last_out" || fail "ctrguide-mpi --help printed no usage"
fi

if [ $fails -ne 0 ]; then
  echo "$fails check(s) failed"
  exit 1
fi
if [ ${#tracer[@]} -eq 0 ]; then
  echo "install checks passed, but without strace the source tree was not watched: skipped"
  exit 77
fi
echo "install checks passed; no run touched $src or $build_real"
