#pragma once
// Seeds for randomised haptics tests: fixed by default, CTR_TEST_SEED overrides; always printed.
#include <cstdint>
#include <cstdio>
#include <cstdlib>

inline std::uint32_t hapticsTestSeed(std::uint32_t fallback) {
  const char* s = std::getenv("CTR_TEST_SEED");
  const std::uint32_t seed =
      s ? static_cast<std::uint32_t>(std::strtoul(s, nullptr, 10)) : fallback;
  std::printf("seed = %u (override with CTR_TEST_SEED)\n", seed);
  return seed;
}
