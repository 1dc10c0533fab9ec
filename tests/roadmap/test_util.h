#pragma once
// Shared helpers of the roadmap tests: seeds (CTR_TEST_SEED), temporary directories.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace ctr::roadmap::test {

inline std::uint64_t testSeed(std::uint64_t fallback = 12345) {
  const char* env = std::getenv("CTR_TEST_SEED");
  const std::uint64_t seed = env ? std::strtoull(env, nullptr, 10) : fallback;
  std::printf("test seed %llu (override with CTR_TEST_SEED)\n",
              static_cast<unsigned long long>(seed));
  return seed;
}

/// A fresh directory under TMPDIR (or /tmp), removed by the caller's choice (left for debugging).
inline std::string tempDir(const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base ? base : "/tmp") + "/ctr_roadmap_" + tag + "_XXXXXX";
  char* d = mkdtemp(tmpl.data());
  return d ? std::string(d) : std::string("/tmp");
}

}  // namespace ctr::roadmap::test
