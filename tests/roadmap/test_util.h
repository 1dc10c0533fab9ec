#pragma once
// Shared helpers of the roadmap tests: seeds (CTR_TEST_SEED), temporary directories.
#include <cstdint>
#include <string>

#include "../support/temp_dir.h"
#include "../support/test_seed.h"

namespace ctr::roadmap::test {

/// The roadmap tests' seed: 12345 unless CTR_TEST_SEED says otherwise (printed).
inline std::uint64_t testSeed(std::uint64_t fallback = 12345) {
  return test_support::testSeed(fallback);
}

/// A fresh directory under TMPDIR (or /tmp), removed by the caller's choice (left for debugging).
inline std::string tempDir(const std::string& tag) { return test_support::tempDir("roadmap", tag); }

}  // namespace ctr::roadmap::test
