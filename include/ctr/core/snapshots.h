#pragma once
// The one contract between the IK pool, the planner and the 1 kHz haptic loop: the plain,
// fixed-capacity, trivially copyable values that cross their thread boundaries
// (docs/architecture.md "Threads and what passes between them"). Extend, do not break.
// World frame W, SI units (m, rad), times on CLOCK_MONOTONIC (monotonicSeconds()).
//
//   loop    -> IK      SetPointSnapshot   Seqlock<SetPointSnapshot>  (IkPool::setSetpoint,
//                                                                     HapticChannels::set_point)
//   IK      -> loop/UI IkSnapshot         Seqlock<IkSnapshot>        (IkPool::output,
//                                                                     HapticChannels::ik)
//   planner -> loop    GuidancePath       TripleBuffer<GuidancePath> (HapticChannels::path)
//   planner -> IK      GuidancePath       shared_ptr<const GuidancePath> (IkPool::setGuidance)
//
// Header only; depends on the standard library alone (kMaxSections, kMaxTubes, kMaxJoints:
// ctr/core/limits.h). GuidancePath is ~620 kB: allocate it with std::make_unique /
// std::make_shared, never on a stack.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "ctr/core/limits.h"

namespace ctr::core {

using Vec3 = std::array<double, 3>;

/// Most samples a guidance path holds (a densely sampled Catmull-Rom spline, SPEC 4).
inline constexpr int kMaxPathSamples = 4096;

/// Seconds on CLOCK_MONOTONIC: the time base of every snapshot. (libstdc++'s steady_clock is
/// clock_gettime(CLOCK_MONOTONIC), the clock the loop's clock_nanosleep deadlines use.)
inline double monotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Set-point mode bits (SetPointSnapshot::mode).
enum SetPointMode : std::uint32_t {
  kModeArmed = 1u << 0,      ///< forces are being rendered
  kModeClutch = 1u << 1,     ///< clutch held: the set-point does not follow the hand
  kModeGuidance = 1u << 2,   ///< guidance constraint active this tick
  kModeForbidden = 1u << 3,  ///< forbidden-region constraint active this tick
  kModeFollow = 1u << 4,     ///< user asks to follow the path
  kModeFault = 1u << 5,      ///< device fault latched (forces zero)
};

/// The set-point p^D the loop (or any driver of the IK) hands to the IK every tick.
struct SetPointSnapshot {
  std::uint64_t tick = 0;  ///< loop tick that produced it
  double t_s = 0;          ///< time it was taken
  Vec3 p_W{};              ///< p^D [m]
  Vec3 z_W{0, 0, 1};       ///< z^D, desired tip direction (unit)
  std::uint32_t buttons = 0;
  std::uint32_t mode = 0;  ///< SetPointMode bits
};

/// The IK's latest arbitrated solution q_opt (14) and its evaluation against the set-point it
/// refers to. q_opt = [phi (n_sections) m, alpha^T (n_tubes) rad].
struct IkSnapshot {
  std::uint64_t seq = 0;  ///< publications so far; 0: none yet
  double t_s = 0;         ///< publication time
  std::int32_t n_sections = 0;
  std::int32_t n_tubes = 0;
  std::int32_t n_q = 0;                        ///< n_sections + n_tubes
  std::array<double, kMaxJoints> q_opt{};      ///< [phi, alpha^T]
  std::array<double, kMaxTubes> alpha_base{};  ///< actuator command alpha^B of q_opt [rad]
  Vec3 p_W_setpoint{};                         ///< the set-point p^D the costs refer to [m]
  Vec3 p_W_tip{};                              ///< tip of q_opt [m]
  Vec3 z_W_tip{};                              ///< tip direction of q_opt (unit; 0: unknown)
  double cost = 0;                             ///< (11) at q_opt (+ unsafe penalty)
  double cost_pos = 0;                         ///< its position term
  double c_col = 0;                            ///< ramp (12) in [0, 1]
  double c_sta = 0;                            ///< ramp (13) in [0, 1]
  double error = 0;                            ///< ||p^D - p^O|| [m]
  double d_col = 0;                            ///< (1) [m]; <= 0: collision
  double d_sta = 0;                            ///< (4) [rad]; < 0: unstable
  bool safe = false;                           ///< d_col > 0 and d_sta >= 0
  std::int32_t winner = -1;  ///< optimiser config that produced q_opt (-1: the start, unknown)
  std::uint64_t improvements = 0;      ///< cost improvements so far (metric vi)
  std::uint64_t setpoint_version = 0;  ///< version of the set-point snapshot the costs refer to

  /// phi_k, k < n_sections.
  double phi(int k) const { return q_opt[static_cast<std::size_t>(k)]; }
  /// alpha^T_i, i < n_tubes.
  double alphaTip(int i) const { return q_opt[static_cast<std::size_t>(n_sections + i)]; }
};

/// A guidance path: consecutive samples p_W form the segments the guidance constraint searches
/// (SPEC 5); per sample, optionally, the joint values q = [phi, alpha^T] (n_q of them) of the
/// path vertex it stands for, from which the IK warm-starts (SPEC 6).
struct GuidancePath {
  std::uint64_t id = 0;          ///< changes with every new path; 0: no path
  std::int32_t n = 0;            ///< samples in use, <= kMaxPathSamples (the loop needs >= 2)
  std::int32_t n_q = 0;          ///< joints per q sample; 0: the path carries no joint values
  std::uint8_t follow = 0;       ///< 1: following the path is asked (guidance also off target)
  std::uint8_t approaching = 0;  ///< 1: approaching a target (guidance wanted)
  double t_s = 0;                ///< publication time
  std::array<Vec3, kMaxPathSamples> p_W{};                          ///< samples [m]
  std::array<std::array<double, kMaxJoints>, kMaxPathSamples> q{};  ///< per sample [phi, alpha^T]
};

static_assert(std::is_trivially_copyable_v<SetPointSnapshot>);
static_assert(std::is_trivially_copyable_v<IkSnapshot>);
static_assert(std::is_trivially_copyable_v<GuidancePath>);

}  // namespace ctr::core
