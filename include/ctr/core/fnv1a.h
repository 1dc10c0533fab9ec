#pragma once
// FNV-1a 64 (Fowler, Noll, Vo): a small, stable, dependency-free content hash over raw bytes.
// One home for the robot, anatomy and scene identity hashes that roadmap files store (the
// roadmap module uses XXH3 for its own file sections; this only identifies models).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace ctr::core {

/// The standard FNV-1a 64 offset basis and prime.
inline constexpr std::uint64_t kFnv1a64Offset = 14695981039346656037ull;
inline constexpr std::uint64_t kFnv1a64Prime = 1099511628211ull;

/// Offset basis of CTRGuide's content hashes (RobotModel, Anatomy, scene): the standard basis
/// with its last decimal digit missing, as first written. Roadmap files store these hashes, so
/// it stays: a different basis would reject every existing file. The mixing is standard.
inline constexpr std::uint64_t kContentHashOffset = 1469598103934665603ull;

/// Incremental FNV-1a 64. Multi-byte values are hashed in memory order (little endian here),
/// at the width the method names; callers pick it explicitly so a hash never changes because a
/// type was widened or narrowed.
class Fnv1a64 {
 public:
  constexpr explicit Fnv1a64(std::uint64_t offset = kFnv1a64Offset) : h_(offset) {}

  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h_ = (h_ ^ p[i]) * kFnv1a64Prime;
  }
  void f64(double v) { bytes(&v, sizeof v); }
  void i64(std::int64_t v) { bytes(&v, sizeof v); }
  void u64(std::uint64_t v) { bytes(&v, sizeof v); }

  std::uint64_t digest() const { return h_; }

 private:
  std::uint64_t h_;
};

/// FNV-1a 64 of a byte string with the given offset basis (the standard one by default).
inline std::uint64_t fnv1a64(std::string_view s, std::uint64_t offset = kFnv1a64Offset) {
  Fnv1a64 h(offset);
  h.bytes(s.data(), s.size());
  return h.digest();
}

}  // namespace ctr::core
