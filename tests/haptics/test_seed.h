#pragma once
// Seeds for randomised haptics tests: fixed by default, CTR_TEST_SEED overrides; always printed
// (tests/support/test_seed.h).
#include <cstdint>

#include "../support/test_seed.h"

inline std::uint32_t hapticsTestSeed(std::uint32_t fallback) {
  return static_cast<std::uint32_t>(ctr::test_support::testSeed(fallback));
}
