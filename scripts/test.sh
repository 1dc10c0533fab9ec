#!/usr/bin/env bash
# Installs, builds (warnings are errors) and runs the whole test suite, then the sanitizer suites.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc)
scripts/build.sh release
ctest --preset release -j "$jobs"
if [ "${CTR_SKIP_SANITIZERS:-0}" != "1" ]; then
  # ASan+UBSan on the tests labelled 'sanitize', TSan on those labelled 'threads'.
  scripts/build.sh asan tests_sanitize
  ctest --preset asan -j "$jobs"
  scripts/build.sh tsan tests_threads
  ctest --preset tsan -j "$jobs"
fi
if [ "${CTR_SKIP_FUZZ:-0}" != "1" ]; then
  # libFuzzer harnesses (clang-14, ASan+UBSan), each for CTR_FUZZ_SECONDS (10 s): 90 s of
  # fuzzing plus the clang build of six modules (README "Fuzzing"). Skipped with a message when
  # clang-14/libfuzzer-14-dev are missing.
  scripts/fuzz.sh
fi
