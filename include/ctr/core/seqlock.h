#pragma once
// A small seqlock snapshot for trivially copyable values (the IK pool's set-point and result, the
// haptic channels, the device state): one writer at a time (several writers must serialise
// among themselves), any number of lock-free readers that never block the writer and are never
// blocked by it for longer than one copy. Neither side allocates or takes a lock (STYLE
// "Real-time code"). For large values read by reference, see haptics::TripleBuffer.
//
// The payload is stored as atomic 64-bit words (Boehm, "Can seqlocks get along with programming
// language memory models?", 2012), so there is no data race in the C++ sense and ThreadSanitizer
// is clean without annotations. No fences (GCC's TSan rejects atomic_thread_fence): words are
// written with release and read with acquire, which on x86 are plain moves. A reader that sees
// any word of a newer write synchronises with that write, so its second read of the sequence
// sees the write's odd count and it retries.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace ctr::core {

template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock<T> needs a trivially copyable T");
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  Seqlock() { store(T{}); }
  explicit Seqlock(const T& v) { store(v); }

  /// Publishes v. Writers must not run concurrently with each other. Wait free.
  void store(const T& v) {
    std::uint64_t buf[kWords] = {};
    std::memcpy(buf, &v, sizeof(T));
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }

  /// One attempt to read a consistent copy; false if a write overlapped (out is then unchanged).
  /// Never blocks. version, if given, receives the version of the value read.
  bool tryLoad(T& out, std::uint64_t* version = nullptr) const {
    const std::uint64_t s1 = seq_.load(std::memory_order_acquire);
    if (s1 & 1u) return false;
    std::uint64_t buf[kWords];
    for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_acquire);
    const std::uint64_t s2 = seq_.load(std::memory_order_relaxed);
    if (s1 != s2) return false;
    std::memcpy(&out, buf, sizeof(T));
    if (version) *version = s1 / 2;
    return true;
  }

  /// Reads a consistent copy, retrying while a write overlaps (a write is one short copy).
  T load(std::uint64_t* version = nullptr) const {
    T out{};
    while (!tryLoad(out, version)) {
    }
    return out;
  }

  /// Number of completed stores, the constructor's included (the version of the current value).
  std::uint64_t version() const { return seq_.load(std::memory_order_acquire) / 2; }

 private:
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> words_[kWords] = {};
};

}  // namespace ctr::core
