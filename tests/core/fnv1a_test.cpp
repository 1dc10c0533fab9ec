// FNV-1a 64: the standard test vectors, incremental hashing, and the project's content-hash
// basis (robot, anatomy and scene hashes in roadmap files depend on it not changing).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "ctr/core/fnv1a.h"

namespace ctr::core {
namespace {

TEST(Fnv1a64, StandardTestVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(kFnv1a64Offset, 0xcbf29ce484222325ull);
}

TEST(Fnv1a64, IncrementalEqualsOneShot) {
  Fnv1a64 h;
  h.bytes("foo", 3);
  h.bytes("", 0);
  h.bytes("bar", 3);
  EXPECT_EQ(h.digest(), fnv1a64("foobar"));
  // Typed helpers hash their 8 bytes in memory order.
  const double d = 0.125;
  const std::int64_t i = -3;
  const std::uint64_t u = 42;
  unsigned char raw[24];
  std::memcpy(raw, &d, 8);
  std::memcpy(raw + 8, &i, 8);
  std::memcpy(raw + 16, &u, 8);
  Fnv1a64 typed(kContentHashOffset), flat(kContentHashOffset);
  typed.f64(d);
  typed.i64(i);
  typed.u64(u);
  flat.bytes(raw, sizeof raw);
  EXPECT_EQ(typed.digest(), flat.digest());
}

TEST(Fnv1a64, ContentHashBasisIsTheOneRoadmapFilesUse) {
  // Not the standard basis (a digit short), kept so stored hashes stay valid.
  EXPECT_EQ(kContentHashOffset, 1469598103934665603ull);
  EXPECT_EQ(fnv1a64("", kContentHashOffset), kContentHashOffset);
  EXPECT_EQ(fnv1a64("foobar", kContentHashOffset), 0x88fad7c0a8ff07f2ull);
}

}  // namespace
}  // namespace ctr::core
