#include "latency_probe.h"

namespace ctr::session::detail {

void LatencyProbe::start(const Eigen::Vector3d& setpoint_W, double t_mono_s) {
  if (state_ != kIdle) ++results_.probes_timed_out;  // a new step before the last ended
  state_ = kWaitSetpoint;
  p_ref_ = setpoint_W;
  tip_ref_ = Eigen::Vector3d::Zero();
  t_start_ = t_mono_s;
  t0_ = 0;
  v0_ = imp0_ = 0;
  got_ik_ = got_robot_ = false;
}

void LatencyProbe::step(const haptics::LoopTick& lt, const core::IkSnapshot& ik,
                        std::uint64_t setpoint_version, const Eigen::Vector3d& tip_W,
                        double now_mono_s) {
  if (state_ == kIdle) return;
  if (lt.fault != 0 || !lt.armed) {  // the robot holds for the fault: not this path's latency
    ++results_.probes_faulted;
    state_ = kIdle;
    return;
  }
  if (state_ == kWaitSetpoint) {
    if ((lt.out.p_W - p_ref_).norm() > kSetpointMove) {
      state_ = kMeasure;
      t0_ = lt.t_mono_s;
      v0_ = setpoint_version;
      imp0_ = ik.improvements;
      tip_ref_ = tip_W;
    } else if (lt.t_mono_s - t_start_ > kTimeout) {
      ++results_.probes_timed_out;
      state_ = kIdle;
    }
    return;
  }
  if (!got_ik_ && ik.setpoint_version >= v0_ && ik.improvements > imp0_) {
    got_ik_ = true;
    results_.ik_latency_s.push_back(ik.t_s - t0_);
  }
  if (!got_robot_ && (tip_W - tip_ref_).norm() > kTipMove) {
    got_robot_ = true;
    results_.robot_latency_s.push_back(now_mono_s - t0_);
  }
  if (got_ik_ && got_robot_) {
    ++results_.probes;
    state_ = kIdle;
  } else if (lt.t_mono_s - t0_ > kTimeout) {
    ++results_.probes_timed_out;
    state_ = kIdle;
  }
}

}  // namespace ctr::session::detail
