#pragma once
// Elasto-plastic friction (Dupont, Hayward, Armstrong, Altpeter 2002) in vector form, applied as
// a frictional constraint (Bowyer & Rodriguez y Baena 2014), SPEC 5. Device frame, SI units.
//
//   F = sigma0 z + sigma1 z' + sigma2 v          (force resisting the motion; the hand feels -F)
//   z' = v - alpha(z, v) |v| z / z_ss(v),  z_ss = f_ss(v) / sigma0,
//   f_ss = f_C + (f_S - f_C) exp(-(|v| / v_s)^2)
//
// Discretisation: position driven (dx per tick), never explicit Euler. Over a sub-step of
// length l along unit direction s with alpha frozen, dz/dl = s - alpha z / z_ss has the exact
// solution z = z + (s z_ss / alpha - z)(1 - exp(-alpha l / z_ss)); alpha = 1 gives SPEC's
// z = s z_ss + (z - s z_ss) exp(-|dx| / z_ss), alpha = 0 the elastic z + dx. Sub-steps are at
// most z_ss / 4 long (so alpha's switching is resolved) and at most kMaxSubsteps per tick.
//
// Cone rule: motion within Theta_apex/2 of the permitted direction n is free; outside, the
// weight w ramps smoothly (raised cosine) to 1 at 90 degrees. The bristle sees only the resisted
// displacement w dx, and the output force is w F: the work exchanged with the hand is then the
// work done on the bristle, so the element stays passive (stored energy <= f_S^2 / (2 sigma0)).
// A distance gain g in [0, 1] scales the force (it limits the range of a constraint).

#include <Eigen/Core>

#include "ctr/core/units.h"

namespace ctr::haptics {

/// Parameters of one frictional constraint (Table I of the paper, SI units).
struct FrictionParams {
  double f_c = 0.6;       ///< Coulomb (sliding) force f_C [N]
  double f_s = 0.8;       ///< static (breakaway) force f_S [N], >= f_c
  double v_s = 0.01;      ///< Stribeck velocity [m/s]
  double sigma0 = 600.0;  ///< bristle stiffness [N/m]
  double sigma1 = 5.0;    ///< bristle damping [N s/m]
  double sigma2 = 1.0;    ///< viscous friction [N s/m]
  double z_ba_ratio =
      0.5;  ///< breakaway z_ba = ratio f_C / sigma0 (< z_ss(v) for all v), in (0, 1)
  double theta_apex = 1.0472;  ///< Theta_apex, full apex angle of the free cone [rad]
  /// z_ss at rest: f_S / sigma0 [m] (Table I's z_c.s.s is f_C / sigma0, the sliding value).
  double zSsStatic() const { return f_s / sigma0; }
  /// Breakaway displacement z_ba [m]: below it the bristle is purely elastic (stick).
  double zBa() const { return z_ba_ratio * f_c / sigma0; }
  /// The defaults of config/haptics/default.yaml (docs/haptics.md justifies them).
  static FrictionParams guidanceDefaults() { return FrictionParams{}; }
  static FrictionParams forbiddenRegionDefaults() {
    FrictionParams p;
    p.f_c = 2.0;
    p.f_s = 2.5;
    p.sigma0 = 2000.0;
    p.sigma1 = 10.0;
    p.sigma2 = 2.0;
    p.theta_apex = core::degToRad(150.0);
    return p;
  }
  /// Upper bound of the energy the element can store and give back [J].
  double energyBound() const { return f_s * f_s / (2.0 * sigma0); }
};

/// Cone weight: 0 when the angle between motion and permitted direction is <= theta_apex/2,
/// 1 at >= 90 degrees, a raised cosine between. cos_angle = cos of that angle.
double coneWeight(double cos_angle, double theta_apex);

/// One frictional element: its state (the bristle z) and the step. Allocation free.
class ElastoPlasticFriction {
 public:
  static constexpr int kMaxSubsteps = 32;

  explicit ElastoPlasticFriction(const FrictionParams& p = {}) : p_(p) {}

  /// Advances by the hand displacement dx over dt and returns the friction force F (opposes the
  /// motion; the hand feels -F). Pure elasto-plastic model, no cone, no gain.
  Eigen::Vector3d step(const Eigen::Vector3d& dx, double dt);

  /// Frictional constraint: permitted direction n (unit, or zero for "nothing permitted"), gain
  /// in [0, 1]. Returns the force on the hand (-w g F). Keeps the last cone weight while the hand
  /// is at rest.
  Eigen::Vector3d constrain(const Eigen::Vector3d& dx, double dt, const Eigen::Vector3d& n,
                            double gain);

  const Eigen::Vector3d& z() const { return z_; }
  double lastWeight() const { return w_; }
  const FrictionParams& params() const { return p_; }
  void setParams(const FrictionParams& p) { p_ = p; }
  void reset() {
    z_.setZero();
    w_ = 1.0;
  }
  /// Steady-state sliding force f_ss(|v|) [N].
  double fSs(double speed) const;

 private:
  FrictionParams p_;
  Eigen::Vector3d z_ = Eigen::Vector3d::Zero();
  double w_ = 1.0;
};

}  // namespace ctr::haptics
