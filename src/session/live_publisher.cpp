#include "live_publisher.h"

#include <cmath>

namespace ctr::session::detail {

void LivePublisher::publish(LiveChannels& live, const SessionEngine& e, const haptics::LoopTick& lt,
                            const Counters& counters) {
  // Loop ticks per second: the loop's time stamps of the last second's ticks.
  if (rate_t0_ < 0 || lt.t_mono_s - rate_t0_ >= 1.0) {
    if (rate_t0_ >= 0) {
      live_.loop_hz = static_cast<double>(lt.tick - rate_tick0_) / (lt.t_mono_s - rate_t0_);
    }
    rate_t0_ = lt.t_mono_s;
    rate_tick0_ = lt.tick;
  }
  live_.record = e.last();
  {  // replay's rate: records since the last one at or before t - 1 s, over their time
    const double t = live_.record.t_s;
    rec_t_[rec_k_ % rec_t_.size()] = t;
    while (rec_j_ + 1 < rec_k_ && rec_k_ - rec_j_ < rec_t_.size() &&
           rec_t_[(rec_j_ + 1) % rec_t_.size()] <= t - 1.0) {
      ++rec_j_;
    }
    const double dt = t - rec_t_[rec_j_ % rec_t_.size()];
    live_.record_hz = dt > 0 ? static_cast<double>(rec_k_ - rec_j_) / dt : std::nan("");
    ++rec_k_;
  }
  live_.targets = static_cast<std::int32_t>(e.targets().size());
  if (live_.record.targets_done != done_seen_) {  // the mask changes only when one is reached
    done_seen_ = live_.record.targets_done;
    live_.targets_done_mask = 0;
    for (int i = 0; i < live_.targets && i < 64; ++i) {
      if (e.targetDone(i)) live_.targets_done_mask |= std::uint64_t{1} << i;
    }
  }
  live_.faults = e.faults();
  live_.arms = counters.arms;
  live_.given_up = e.targetsGivenUp();
  live_.ticks_lost = counters.ticks_lost;
  live_.session_late = counters.session_late;
  live_.valid = 1;
  live.state.store(live_);
}

void LivePublisher::publishPath(LiveChannels& live, const haptics::GuidancePath& p,
                                std::uint64_t id) {
  LivePath& b = live.path.back();
  b.id = id;
  b.n = id == 0 ? 0 : p.n;
  for (int i = 0; i < b.n; ++i)
    b.p_W[static_cast<std::size_t>(i)] = p.p_W[static_cast<std::size_t>(i)];
  live.path.publish();
}

void LivePublisher::end(LiveChannels& live) {
  live_.ended = 1;
  live.state.store(live_);
}

}  // namespace ctr::session::detail
