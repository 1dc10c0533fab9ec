#pragma once
// One tick of the haptic loop (SPEC 5): device-to-workspace mapping, the set-point for IK, the
// guidance and forbidden-region frictional constraints, host-side saturation. The tick
// allocates nothing, locks nothing, logs nothing and throws nothing (tests/haptics/tick_test).

#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ctr/haptics/constraints.h"
#include "ctr/haptics/friction.h"
#include "ctr/haptics/channels.h"

namespace ctr::haptics {

/// Device (D) to robot workspace (W) mapping: p_W = offset_W + scale R_WD p_D, with clutching
/// (while the clutch is held the set-point stays put; on release the offset absorbs the hand's
/// travel, so the robot does not jump).
struct MappingParams {
  double scale = 0.5;                                  ///< workspace metres per hand metre
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();  ///< device axes in the world
  Eigen::Vector3d offset_W = Eigen::Vector3d::Zero();  ///< p_W for p_D = 0 [m]
};

/// Range of a constraint: full strength up to d_full, raised-cosine fade to 0 at d_max [m].
struct ConstraintRange {
  double d_full = 0.005;
  double d_max = 0.015;
};

/// Everything a tick needs (config/haptics/default.yaml, loadHapticsConfig).
struct TickConfig {
  MappingParams mapping;
  FrictionParams gvf = FrictionParams::guidanceDefaults();          ///< guidance fixture
  FrictionParams frvf = FrictionParams::forbiddenRegionDefaults();  ///< forbidden region
  ConstraintRange gvf_range{0.010, 0.030};
  ConstraintRange frvf_range{0.001, 0.004};
  double gvf_blend = 0.001;  ///< on the path the permitted direction turns along it [m]
  double force_limit = 3.0;  ///< host saturation of |F| [N]
  double arm_ramp_s = 0.2;   ///< after ARM the limit rises linearly over this time [s]
  std::uint32_t clutch_button = 1u << 1;  ///< device button bit that clutches
  std::uint32_t follow_button = 1u << 0;  ///< device button bit that asks to follow the path
};

/// What the tick reads: the device, and the latest snapshots (null when none was published).
struct TickInput {
  double t_s = 0;                                 ///< loop time [s]
  double dt = 1e-3;                               ///< tick period [s]
  Eigen::Vector3d p_D = Eigen::Vector3d::Zero();  ///< hand position [m], device frame
  std::uint32_t buttons = 0;
  bool armed = false;  ///< forces may be rendered
  bool fresh = true;   ///< a new device state arrived since the last tick
  const GuidancePath* path = nullptr;
  const IkSnapshot* ik = nullptr;
};

/// What the tick produces.
struct TickOutput {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();       ///< set-point p^D [m]
  Eigen::Vector3d f_D = Eigen::Vector3d::Zero();       ///< force to render, device frame [N]
  Eigen::Vector3d f_gvf_D = Eigen::Vector3d::Zero();   ///< guidance part [N]
  Eigen::Vector3d f_frvf_D = Eigen::Vector3d::Zero();  ///< forbidden-region part [N]
  double d_path = -1;      ///< distance to the path [m], -1 without path
  double d_wall = -1;      ///< distance to the anatomy [m], -1 without anatomy
  std::uint32_t mode = 0;  ///< SetPointMode bits
  bool saturated = false;
};

/// The per-tick computation with its state (friction bristles, clutch, previous hand position).
/// Model-versus-data: the anatomy is shared read-only; the tick owns its scratch state.
class HapticTick {
 public:
  HapticTick(const TickConfig& config, std::shared_ptr<const NearestSurface> anatomy);
  /// One tick. Real-time safe.
  void step(const TickInput& in, TickOutput& out);
  /// Forget the friction state and the previous hand position (after a fault or re-arm).
  void reset();
  const TickConfig& config() const { return cfg_; }

 private:
  TickConfig cfg_;
  std::shared_ptr<const NearestSurface> anatomy_;
  ElastoPlasticFriction gvf_, frvf_;
  PathIndex path_index_;
  Eigen::Vector3d offset_W_;
  Eigen::Vector3d p_D_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_W_hold_ = Eigen::Vector3d::Zero();
  bool have_prev_ = false;
  bool clutched_ = false;
  bool was_armed_ = false;
  double t_armed_ = 0;
};

/// Weight of a ConstraintRange at distance d: 1 up to d_full, raised cosine to 0 at d_max.
double rangeGain(double d, const ConstraintRange& r);

}  // namespace ctr::haptics
