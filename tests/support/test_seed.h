#pragma once
// Seeds of randomised tests (STYLE "Tests"): every test names its default seed where it uses it,
// CTR_TEST_SEED overrides them all, and the seed is printed so that a failure can be replayed
// (CTR_TEST_SEED=7 ctest -R ...). The one implementation behind each module's test helper.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace ctr::test_support {

/// CTR_TEST_SEED when set, else `fallback`; not printed (the caller prints it).
inline std::uint64_t envSeed(std::uint64_t fallback) {
  const char* env = std::getenv("CTR_TEST_SEED");
  return env != nullptr ? std::strtoull(env, nullptr, 10) : fallback;
}

/// envSeed(fallback), printed as "test seed N (override with CTR_TEST_SEED)".
inline std::uint64_t testSeed(std::uint64_t fallback) {
  const std::uint64_t seed = envSeed(fallback);
  std::printf("test seed %llu (override with CTR_TEST_SEED)\n",
              static_cast<unsigned long long>(seed));
  return seed;
}

}  // namespace ctr::test_support
