#pragma once
// What a real-time session shows its UI (internal to ctr_session; session thread only): the
// tick's LiveSnapshot (wait free, about 700 bytes) with the loop's and the records' rates, and
// the published guidance path's samples.

#include <array>
#include <cstddef>
#include <cstdint>

#include "ctr/haptics/channels.h"
#include "ctr/haptics/loop.h"
#include "ctr/session/engine.h"
#include "ctr/session/live.h"

namespace ctr::session::detail {

class LivePublisher {
 public:
  /// The counters the session thread keeps, as of this tick.
  struct Counters {
    std::int32_t arms = 0;
    std::uint64_t ticks_lost = 0, session_late = 0;
  };
  /// The engine's state after the loop tick lt.
  void publish(LiveChannels& live, const SessionEngine& engine, const haptics::LoopTick& lt,
               const Counters& counters);
  /// The path's samples (id 0: none), as the kPlan event logs them.
  static void publishPath(LiveChannels& live, const haptics::GuidancePath& path, std::uint64_t id);
  /// The session thread has stopped.
  void end(LiveChannels& live);

 private:
  LiveSnapshot live_;
  double rate_t0_ = -1;
  std::uint64_t rate_tick0_ = 0;
  std::int32_t done_seen_ = -1;
  std::array<double, 4096> rec_t_{};  // the last records' t_s
  std::size_t rec_k_ = 0, rec_j_ = 0;
};

}  // namespace ctr::session::detail
