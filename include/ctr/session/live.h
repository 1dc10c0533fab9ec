#pragma once
// What a real-time session shows to a UI thread and takes from it (the window, docs/render.md):
//
//   session thread --LiveSnapshot (Seqlock, every tick)------------------> UI thread
//                  --LivePath (TripleBuffer, when the published path changes)--> UI thread
//   UI thread      --ActionRequest (SpscRing, source kUi)----------------> session thread
//
// The UI reads the newest values without waiting and pushes actions without blocking; the
// session thread drains the ring at its next tick and logs each action as an event with its
// source. One reader and one writer per channel (docs/architecture.md, "what crosses a thread
// boundary").

#include <array>
#include <cstdint>
#include <type_traits>

#include "ctr/core/seqlock.h"
#include "ctr/core/snapshots.h"
#include "ctr/core/spsc_ring.h"
#include "ctr/haptics/handover.h"
#include "ctr/session/engine.h"
#include "ctr/session/session_log.h"

namespace ctr::session {

/// The session's state at one tick, for a UI.
struct LiveSnapshot {
  SessionRecord record;                 ///< the engine's record of the tick (what the log holds)
  std::uint64_t targets_done_mask = 0;  ///< bit i: target i reached (first 64 targets)
  std::int32_t targets = 0;             ///< targets of the task
  std::int32_t faults = 0;              ///< device faults so far
  std::int32_t arms = 0;                ///< successful ARMs (the first included)
  std::int32_t given_up = 0;            ///< targets the operator moved on from
  double loop_hz = 0;                   ///< loop ticks per second over the last second
  /// Records per second of session time over the last second, as `replay` computes it from
  /// the log (render::SessionFrames): the overlay's "loop" value, so both draw the same text.
  double record_hz = 0;
  std::uint64_t ticks_lost = 0;    ///< loop ticks the session thread never saw
  std::uint64_t session_late = 0;  ///< session wake-ups more than 5 ms late
  std::uint8_t valid = 0;          ///< 1 once the first tick is published
  std::uint8_t ended = 0;          ///< 1: the session thread has stopped
};
static_assert(std::is_trivially_copyable_v<LiveSnapshot>);

/// The published guidance path's samples (what the kPlan event logs).
struct LivePath {
  std::uint64_t id = 0;  ///< 0: none
  std::int32_t n = 0;
  std::array<core::Vec3, core::kMaxPathSamples> p_W{};
};

/// The channels between a real-time session and one UI thread. Large: allocate on the heap.
struct LiveChannels {
  core::Seqlock<LiveSnapshot> state;          ///< writer: session thread; reader: UI
  haptics::TripleBuffer<LivePath> path;       ///< writer: session thread; reader: UI
  core::SpscRing<ActionRequest, 64> actions;  ///< writer: UI; reader: session thread
};

}  // namespace ctr::session
