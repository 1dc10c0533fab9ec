#!/usr/bin/env bash
# Installs, builds (warnings are errors) and runs the whole test suite, then the sanitizer suites
# and the fuzz stage. Prints each stage's wall time as it ends and a table of them at the end
# (docs/benchmarks.md "CI time" keeps the measured figures).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
stages=()
t_all=$SECONDS
stage() {  # stage NAME command...: runs the command, records and prints its wall time
  local name=$1 t0=$SECONDS
  shift
  echo "== stage $name"
  "$@"
  local dt=$((SECONDS - t0))
  stages+=("$(printf '%-16s %4d min %02d s' "$name" $((dt / 60)) $((dt % 60)))")
  echo "== stage $name: ${dt} s"
}
stage setup scripts/setup.sh
stage build-release scripts/build.sh release
stage test-release ctest --preset release -j "$jobs"
if [ "${CTR_SKIP_SANITIZERS:-0}" != "1" ]; then
  # ASan+UBSan on the tests labelled 'sanitize', TSan on those labelled 'threads'.
  stage build-asan scripts/build.sh asan tests_sanitize
  stage test-asan ctest --preset asan -j "$jobs"
  stage build-tsan scripts/build.sh tsan tests_threads
  stage test-tsan ctest --preset tsan -j "$jobs"
fi
if [ "${CTR_SKIP_FUZZ:-0}" != "1" ]; then
  # libFuzzer harnesses (clang-14, ASan+UBSan), each for CTR_FUZZ_SECONDS (10 s), plus the clang
  # build of six modules (README "Fuzzing"). Skipped with a message when clang-14/libfuzzer-14-dev
  # are missing.
  stage fuzz scripts/fuzz.sh
fi
echo "== stage times (wall)"
printf '%s\n' "${stages[@]}"
dt=$((SECONDS - t_all))
printf '%-16s %4d min %02d s\n' total $((dt / 60)) $((dt % 60))
