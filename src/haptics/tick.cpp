#include "ctr/haptics/tick.h"

#include <algorithm>
#include <cmath>

#include "ctr/core/units.h"

namespace ctr::haptics {

double rangeGain(double d, const ConstraintRange& r) {
  if (d <= r.d_full) return 1.0;
  if (d >= r.d_max) return 0.0;
  const double u = (d - r.d_full) / (r.d_max - r.d_full);
  return 0.5 + 0.5 * std::cos(core::kPi * u);
}

HapticTick::HapticTick(const TickConfig& config, std::shared_ptr<const NearestSurface> anatomy)
    : cfg_(config),
      anatomy_(std::move(anatomy)),
      gvf_(config.gvf),
      frvf_(config.frvf),
      offset_W_(config.mapping.offset_W) {}

void HapticTick::reset() {
  gvf_.reset();
  frvf_.reset();
  have_prev_ = false;
}

void HapticTick::step(const TickInput& in, TickOutput& out) {
  const MappingParams& m = cfg_.mapping;
  out = TickOutput{};
  const bool clutch = (in.buttons & cfg_.clutch_button) != 0;

  // Mapping with clutch.
  if (clutch && !clutched_) p_W_hold_ = offset_W_ + m.scale * (m.R_WD * in.p_D);
  if (!clutch && clutched_) offset_W_ = p_W_hold_ - m.scale * (m.R_WD * in.p_D);
  clutched_ = clutch;
  out.p_W = clutch ? p_W_hold_ : Eigen::Vector3d(offset_W_ + m.scale * (m.R_WD * in.p_D));

  const Eigen::Vector3d dx_D =
      have_prev_ ? Eigen::Vector3d(in.p_D - p_D_prev_) : Eigen::Vector3d::Zero();
  p_D_prev_ = in.p_D;
  have_prev_ = true;
  const double dt = in.dt > 0.0 ? in.dt : 1e-3;
  if (clutch) {
    out.mode |= kModeClutch;
    gvf_.reset();
    frvf_.reset();
  }

  // Guidance: only while not in collision, and while approaching a target or asked to follow.
  const bool follow = (in.buttons & cfg_.follow_button) != 0 || (in.path && in.path->follow);
  if (follow) out.mode |= kModeFollow;
  const bool in_collision = in.ik && in.ik->seq != 0 && in.ik->d_col < 0.0;
  bool gvf_on = false;
  if (in.path && in.path->n >= 2) {
    path_index_.update(*in.path);  // O(n) only when a new path was published
    const PathHit hit = path_index_.closest(out.p_W);
    out.d_path = hit.distance;
    gvf_on = !clutch && !in_collision && (follow || in.path->approaching);
    if (gvf_on) {
      const Eigen::Vector3d n_W = (hit.point_W - out.p_W) + cfg_.gvf_blend * hit.tangent_W;
      const double nn = n_W.norm();
      const Eigen::Vector3d n_D =
          nn > 0.0 ? Eigen::Vector3d(m.R_WD.transpose() * (n_W / nn)) : Eigen::Vector3d::Zero();
      out.f_gvf_D = gvf_.constrain(dx_D, dt, n_D, rangeGain(hit.distance, cfg_.gvf_range));
      out.mode |= kModeGuidance;
    }
  }
  if (!gvf_on) gvf_.reset();

  // Forbidden region: nearest anatomy point.
  bool frvf_on = false;
  if (anatomy_) {
    const SurfaceHit hit = anatomy_->nearest(out.p_W);
    if (hit.valid) {
      out.d_wall = hit.penetrated ? -hit.distance : hit.distance;
      const double g = hit.penetrated ? 1.0 : rangeGain(hit.distance, cfg_.frvf_range);
      if (!clutch && g > 0.0) {
        const Eigen::Vector3d n_D = m.R_WD.transpose() * hit.permitted_W;
        out.f_frvf_D = frvf_.constrain(dx_D, dt, n_D, g);
        out.mode |= kModeForbidden;
        frvf_on = true;
      }
    }
  }
  if (!frvf_on) frvf_.reset();

  // Host saturation: keep the direction, cap the norm; after arming, ramp the cap up.
  if (in.armed && !was_armed_) {  // a fresh ARM starts from relaxed bristles
    t_armed_ = in.t_s;
    gvf_.reset();
    frvf_.reset();
    out.f_gvf_D.setZero();
    out.f_frvf_D.setZero();
  }
  was_armed_ = in.armed;
  Eigen::Vector3d f = out.f_gvf_D + out.f_frvf_D;
  double cap = cfg_.force_limit;
  if (cfg_.arm_ramp_s > 0.0) cap *= std::clamp((in.t_s - t_armed_) / cfg_.arm_ramp_s, 0.0, 1.0);
  const double fn = f.norm();
  if (!std::isfinite(fn)) {
    f.setZero();
    reset();
  } else if (fn > cap) {
    f *= cap / fn;
    out.saturated = true;
  }
  if (!in.armed) {
    f.setZero();
  } else {
    out.mode |= kModeArmed;
  }
  out.f_D = f;
}

}  // namespace ctr::haptics
