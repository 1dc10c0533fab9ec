#pragma once
// Lock-free hand-over of plain values between one writer thread and one reader thread, for the
// 1 kHz loop (STYLE "Real-time code"): neither side ever blocks, allocates or takes a lock.
//
//   Seqlock<T>     small T (<= a few hundred bytes), copied on every read. The reader retries
//                  while a write is in progress; the writer never waits. Payload words are
//                  relaxed atomics, so the race is defined behaviour and ThreadSanitizer-clean.
//   TripleBuffer<T> large T (a guidance path): the reader gets a const reference to the newest
//                  complete value without copying it; the writer fills a back buffer in place.
//
// Both are single-writer, single-reader. Several writers must serialise among themselves.
// T must be trivially copyable (use std::array, not Eigen types, inside snapshots).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace ctr::haptics {

template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock<T> needs a trivially copyable T");

 public:
  Seqlock() { write(T{}); }

  /// Publishes v (writer thread). Wait free.
  void write(const T& v) {
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::uint64_t tmp[kWords] = {};
    std::memcpy(tmp, &v, sizeof(T));
    // Release stores (free on x86): a reader that sees any new word also sees the odd sequence.
    // No standalone fences, which ThreadSanitizer cannot follow.
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(tmp[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }

  /// One attempt to read (reader thread): false if a write was in progress; out is then unchanged.
  bool tryRead(T& out) const {
    const std::uint32_t s1 = seq_.load(std::memory_order_acquire);
    if (s1 & 1u) return false;
    std::uint64_t tmp[kWords];
    for (std::size_t i = 0; i < kWords; ++i) tmp[i] = words_[i].load(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) != s1) return false;
    std::memcpy(&out, tmp, sizeof(T));
    return true;
  }

  /// Reads a consistent value, retrying while the writer is mid-write (it never blocks long).
  T read() const {
    T out{};
    while (!tryRead(out)) {
    }
    return out;
  }

  /// Number of completed writes (changes when a new value is published).
  std::uint32_t version() const { return seq_.load(std::memory_order_acquire) / 2u; }

 private:
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::uint64_t> words_[kWords];
};

template <class T>
class TripleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "TripleBuffer<T> needs a trivially copyable T");

 public:
  TripleBuffer() = default;
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Writer: the buffer to fill (not visible to the reader until publish()).
  T& back() { return slots_[back_].value; }
  /// Writer: makes back() the newest value; back() then refers to another buffer.
  void publish() {
    back_ = middle_.exchange(static_cast<std::uint8_t>(back_ | kDirty), std::memory_order_acq_rel) &
            kIndex;
  }
  /// Writer: copies v into the back buffer and publishes it.
  void publish(const T& v) {
    back() = v;
    publish();
  }

  /// Reader: takes the newest published value if there is one; returns true if it changed.
  bool update() {
    if (!(middle_.load(std::memory_order_relaxed) & kDirty)) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  /// Reader: the value taken by the last update() (value-initialised T before any).
  const T& front() const { return slots_[front_].value; }

 private:
  static constexpr std::uint8_t kDirty = 0x4, kIndex = 0x3;
  struct alignas(64) Slot {
    T value{};
  };
  Slot slots_[3];
  std::uint8_t back_ = 0;                     // writer only
  std::atomic<std::uint8_t> middle_{1};       // shared
  std::uint8_t front_ = 2;                    // reader only
};

}  // namespace ctr::haptics
