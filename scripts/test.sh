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
