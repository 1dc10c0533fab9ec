#include "ctr/haptics/friction.h"

#include <algorithm>
#include <cmath>

#include "ctr/core/units.h"

namespace ctr::haptics {
namespace {
using core::kPi;
constexpr double kRestMotion = 1e-9;  // [m] per tick: below this the hand is at rest
}  // namespace

double coneWeight(double cos_angle, double theta_apex) {
  const double half = std::clamp(0.5 * theta_apex, 0.0, 0.5 * kPi - 1e-3);
  const double theta = std::acos(std::clamp(cos_angle, -1.0, 1.0));
  if (theta <= half) return 0.0;
  if (theta >= 0.5 * kPi) return 1.0;
  return 0.5 - 0.5 * std::cos(kPi * (theta - half) / (0.5 * kPi - half));
}

double ElastoPlasticFriction::fSs(double speed) const {
  const double r = speed / p_.v_s;
  return p_.f_c + (p_.f_s - p_.f_c) * std::exp(-r * r);
}

Eigen::Vector3d ElastoPlasticFriction::step(const Eigen::Vector3d& dx, double dt) {
  const double len = dx.norm();
  const Eigen::Vector3d v = dx / dt;
  if (len <= 0.0) return p_.sigma0 * z_;
  const double z_ss = fSs(len / dt) / p_.sigma0;
  const double z_ba = p_.z_ba_ratio * p_.f_c / p_.sigma0;  // constant, < z_ss(v) for every v
  const Eigen::Vector3d s = dx / len;
  const Eigen::Vector3d z_old = z_;
  const int n = std::clamp(static_cast<int>(std::ceil(len / (0.25 * z_ss))), 1, kMaxSubsteps);
  const double h = len / n;
  for (int i = 0; i < n; ++i) {
    const double zn = z_.norm();
    double alpha;
    if (z_.dot(s) <= 0.0 || zn <= z_ba) {
      alpha = 0.0;
    } else if (zn >= z_ss) {
      alpha = 1.0;
    } else {
      alpha = 0.5 + 0.5 * std::sin(kPi * (zn - 0.5 * (z_ss + z_ba)) / (z_ss - z_ba));
    }
    if (alpha < 1e-12) {
      z_ += h * s;  // elastic: the bristle follows the hand
    } else {
      const double f = -std::expm1(-alpha * h / z_ss);  // exact for frozen alpha
      z_ += ((z_ss / alpha) * s - z_) * f;
    }
  }
  const double zn = z_.norm();
  if (zn > z_ss) z_ *= z_ss / zn;  // never store more than the sliding deflection
  const Eigen::Vector3d zdot = (z_ - z_old) / dt;
  // Bristle damping is dissipative as long as it opposes the motion; drop it otherwise (only a
  // clamp above can turn it), so the element stays passive.
  const Eigen::Vector3d damping =
      zdot.dot(dx) > 0.0 ? Eigen::Vector3d(p_.sigma1 * zdot) : Eigen::Vector3d::Zero();
  return p_.sigma0 * z_ + damping + p_.sigma2 * v;
}

Eigen::Vector3d ElastoPlasticFriction::constrain(const Eigen::Vector3d& dx, double dt,
                                                 const Eigen::Vector3d& n, double gain) {
  const double len = dx.norm();
  if (len > kRestMotion) {
    const double nn = n.norm();
    w_ = nn > 0.0 ? coneWeight(dx.dot(n) / (len * nn), p_.theta_apex) : 1.0;
  }
  const double c = w_ * std::clamp(gain, 0.0, 1.0);
  return -c * step(c * dx, dt);
}

}  // namespace ctr::haptics
