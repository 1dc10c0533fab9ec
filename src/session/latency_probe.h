#pragma once
// Latency probes of a real-time session (internal to ctr_session; session thread only): a
// scripted set-point step is timed from the loop tick that first carries it to the IK pool's
// first improvement for it (ik latency) and to the robot's tip moving (robot latency).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ctr/core/snapshots.h"
#include "ctr/haptics/loop.h"

namespace ctr::session::detail {

/// What the probes measured.
struct ProbeResults {
  std::vector<double> ik_latency_s, robot_latency_s;
  int probes = 0;            ///< probes that measured both
  int probes_timed_out = 0;  ///< gave up after kProbeTimeout, or replaced by a new step
  int probes_faulted = 0;    ///< a device fault or disarm during the probe
};

class LatencyProbe {
 public:
  static constexpr double kSetpointMove =
      20e-6;                                ///< the set-point moved: a step reached the loop [m]
  static constexpr double kTipMove = 1e-6;  ///< the robot's tip moved [m]
  static constexpr double kTimeout = 2.0;   ///< a probe gives up after this long [s]

  /// A scripted step starts at the loop tick's time; the set-point before it is setpoint_W.
  void start(const Eigen::Vector3d& setpoint_W, double t_mono_s);
  bool active() const { return state_ != kIdle; }
  /// One loop tick while active(): the tick, the pool's output, the pool's set-point version
  /// (the relay of this tick's or a newer set-point), the robot's tip and the clock now.
  void step(const haptics::LoopTick& lt, const core::IkSnapshot& ik, std::uint64_t setpoint_version,
            const Eigen::Vector3d& tip_W, double now_mono_s);
  const ProbeResults& results() const { return results_; }

 private:
  enum State { kIdle, kWaitSetpoint, kMeasure } state_ = kIdle;
  Eigen::Vector3d p_ref_ = Eigen::Vector3d::Zero(), tip_ref_ = Eigen::Vector3d::Zero();
  double t_start_ = 0, t0_ = 0;
  std::uint64_t v0_ = 0, imp0_ = 0;
  bool got_ik_ = false, got_robot_ = false;
  ProbeResults results_;
};

}  // namespace ctr::session::detail
