#!/usr/bin/env bash
# The fuzz stage (README "Fuzzing"): builds the libFuzzer harnesses (preset fuzz: clang-14,
# ASan+UBSan) and runs each for CTR_FUZZ_SECONDS (default 10) on its seed corpus, in a scratch
# copy so the committed corpus stays small. A crash stops the stage; its input is left in
# build/fuzz/crashes/<harness>/ (copy it to tests/fuzz/regressions/<harness>/ once fixed).
# Usage: scripts/fuzz.sh [harness...]  (default: every harness)
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang++-14 >/dev/null 2>&1 ||
   ! ls /usr/lib/llvm-14/lib/clang/14*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "fuzz: skipped (clang-14 or libfuzzer-14-dev missing; scripts/setup.sh installs them)"
  exit 0
fi
seconds=${CTR_FUZZ_SECONDS:-10}
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(robot_yaml scene_yaml haptics_yaml mesh roadmap journal session_log wire device_command)
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for h in "${harnesses[@]}"; do
  exe=build/fuzz/tests/fuzz/${h}_fuzz
  [ -x "$exe" ] || { echo "fuzz: $h not built (module missing)"; continue; }
  work=build/fuzz/work/$h crashes=build/fuzz/crashes/$h
  rm -rf "$work"; mkdir -p "$work" "$crashes"
  cp tests/fuzz/corpus/$h/* "$work"/ 2>/dev/null || true
  [ -d tests/fuzz/regressions/$h ] && cp tests/fuzz/regressions/$h/* "$work"/ 2>/dev/null || true
  echo "fuzz: $h for ${seconds} s"
  if ! "$exe" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -timeout=10 \
       -artifact_prefix="$crashes/" -print_final_stats=1 "$work" >"build/fuzz/$h.log" 2>&1; then
    echo "fuzz: $h FAILED; input in $crashes/, log build/fuzz/$h.log"; tail -40 "build/fuzz/$h.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::new_units_added" "build/fuzz/$h.log" |
      tr '\n' ' ' | sed "s/^/fuzz: $h: /"; echo
  fi
done
exit $status
