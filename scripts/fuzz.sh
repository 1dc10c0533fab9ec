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
# One harness: fuzz it for $seconds on a scratch copy of its corpus and regressions. Its summary
# (or failure) goes to build/fuzz/$h.summary, printed in harness order once all have run.
run_harness() {
  local h=$1 exe=build/fuzz/tests/fuzz/${1}_fuzz
  local work=build/fuzz/work/$1 crashes=build/fuzz/crashes/$1 summary=build/fuzz/$1.summary
  rm -f "$summary"
  echo 1 >"build/fuzz/$h.status"  # until it has run and passed
  if [ ! -x "$exe" ]; then
    echo "fuzz: $h not built (module missing)" >"$summary"
    echo 0 >"build/fuzz/$h.status"
    return 0
  fi
  rm -rf "$work"; mkdir -p "$work" "$crashes"
  cp tests/fuzz/corpus/$h/* "$work"/ 2>/dev/null || true
  [ -d tests/fuzz/regressions/$h ] && cp tests/fuzz/regressions/$h/* "$work"/ 2>/dev/null || true
  if ! "$exe" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -timeout=10 \
       -artifact_prefix="$crashes/" -print_final_stats=1 "$work" >"build/fuzz/$h.log" 2>&1; then
    { echo "fuzz: $h FAILED; input in $crashes/, log build/fuzz/$h.log"
      tail -40 "build/fuzz/$h.log"; } >"$summary"
    echo 1 >"build/fuzz/$h.status"
    return 0
  fi
  echo 0 >"build/fuzz/$h.status"
  { grep -E "stat::number_of_executed_units|stat::new_units_added" "build/fuzz/$h.log" |
      tr '\n' ' ' | sed "s/^/fuzz: $h: /"; echo; } >"$summary"
}
# Harnesses run CTR_FUZZ_JOBS at a time (default: one per core): each is one process on one core
# for the same fixed time, so running them side by side keeps every run's length and halves the
# stage's wall time on 2 cores (docs/benchmarks.md "CI time").
fuzz_jobs=${CTR_FUZZ_JOBS:-$(nproc)}
for h in "${harnesses[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$fuzz_jobs" ]; do wait -n || true; done
  echo "fuzz: $h for ${seconds} s"
  run_harness "$h" &
done
wait
# A harness whose status file is missing or not 0 failed (or its runner died).
status=0
for h in "${harnesses[@]}"; do
  cat "build/fuzz/$h.summary" 2>/dev/null || echo "fuzz: $h left no summary"
  [ "$(cat "build/fuzz/$h.status" 2>/dev/null)" = 0 ] || status=1
done
exit $status
