#pragma once
// Lock-free hand-over of plain values between one writer thread and one reader thread (the
// mechanisms; the haptic loop's channels built on them: channels.h), for the
// 1 kHz loop (STYLE "Real-time code"): neither side ever blocks, allocates or takes a lock.
//
//   Seqlock<T>     small T (<= a few hundred bytes), copied on every read: core::Seqlock
//                  (include/ctr/core/seqlock.h, shared with the IK pool). The reader retries
//                  while a write is in progress; the writer never waits. Payload words are
//                  atomics, so the race is defined behaviour and ThreadSanitizer-clean.
//   TripleBuffer<T> large T (a guidance path): the reader gets a const reference to the newest
//                  complete value without copying it; the writer fills a back buffer in place.
//
// Both are single-writer. Several writers must serialise among themselves.
// T must be trivially copyable (use std::array, not Eigen types, inside snapshots).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "ctr/core/seqlock.h"

namespace ctr::haptics {

/// The seqlock is the one in ctr/core (shared with the IK pool): store(), load(), tryLoad(),
/// version().
using core::Seqlock;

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
  std::uint8_t back_ = 0;                // writer only
  std::atomic<std::uint8_t> middle_{1};  // shared
  std::uint8_t front_ = 2;               // reader only
};

}  // namespace ctr::haptics
