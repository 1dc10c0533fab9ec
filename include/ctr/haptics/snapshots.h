#pragma once
// The plain, fixed-capacity values exchanged with the 1 kHz haptic loop (CONTRACT with the IK
// and planner modules: extend, do not break). World frame W, SI units, times on CLOCK_MONOTONIC
// (monotonicSeconds()).
//
//   planner -> loop : GuidancePath   through TripleBuffer<GuidancePath>   (HapticChannels::path)
//   IK      -> loop : IkSnapshot     through Seqlock<IkSnapshot>          (HapticChannels::ik)
//   loop    -> IK   : SetPointSnapshot through Seqlock<SetPointSnapshot>
//   (HapticChannels::set_point)

#include <array>
#include <cstdint>

#include "ctr/haptics/snapshot.h"

namespace ctr::haptics {

using Vec3 = std::array<double, 3>;

/// Seconds on CLOCK_MONOTONIC: the time base of every snapshot.
double monotonicSeconds();

/// Most samples a published path may hold (a densely sampled Catmull-Rom spline, SPEC 4).
constexpr int kMaxPathSamples = 4096;
/// Most joints an IK snapshot carries (2 per tube, up to 8 tubes).
constexpr int kMaxJoints = 16;

/// A guidance path, published by the planner: consecutive samples form the segments that the
/// guidance constraint searches exhaustively (SPEC 5).
struct GuidancePath {
  std::uint64_t id = 0;          ///< changes with every new path; 0: no path
  std::int32_t n = 0;            ///< samples in use (0 or >= 2), <= kMaxPathSamples
  std::uint8_t follow = 0;       ///< 1: following the path is asked (guidance also off target)
  std::uint8_t approaching = 0;  ///< 1: approaching a target (guidance wanted)
  double t_s = 0;                ///< publication time
  std::array<Vec3, kMaxPathSamples> p_W{};  ///< samples [m]
};

/// The IK module's latest arbitrated solution (14).
struct IkSnapshot {
  std::uint64_t seq = 0;                   ///< increments per publication; 0: none yet
  double t_s = 0;                          ///< publication time
  Vec3 p_W_setpoint{};                     ///< the set-point p^D it solved for [m]
  Vec3 p_W_tip{};                          ///< tip position of q_opt [m]
  Vec3 z_W_tip{};                          ///< tip direction of q_opt (unit)
  std::int32_t n_q = 0;                    ///< joints used in q_opt
  std::array<double, kMaxJoints> q_opt{};  ///< joint values (rad, m)
  double cost = 0;                         ///< (11) at q_opt
  double d_col = 0;                        ///< (1) [m]; negative: collision
  double d_sta = 0;                        ///< (4) [rad]
  std::int32_t optimiser = -1;             ///< which optimiser produced q_opt, -1 unknown
};

/// Set-point mode bits.
enum SetPointMode : std::uint32_t {
  kModeArmed = 1u << 0,      ///< forces are being rendered
  kModeClutch = 1u << 1,     ///< clutch held: the set-point does not follow the hand
  kModeGuidance = 1u << 2,   ///< guidance constraint active this tick
  kModeForbidden = 1u << 3,  ///< forbidden-region constraint active this tick
  kModeFollow = 1u << 4,     ///< user asks to follow the path
  kModeFault = 1u << 5,      ///< device fault latched (forces zero)
};

/// The set-point the loop hands to IK every tick.
struct SetPointSnapshot {
  std::uint64_t tick = 0;  ///< loop tick that produced it
  double t_s = 0;
  Vec3 p_W{};         ///< p^D [m]
  Vec3 z_W{0, 0, 1};  ///< z^D, desired tip direction (unit)
  std::uint32_t buttons = 0;
  std::uint32_t mode = 0;  ///< SetPointMode bits
};

/// The three channels, owned by whoever wires the threads together (the app); shared by
/// reference. Allocate with std::make_unique (the path buffer is ~300 kB).
struct HapticChannels {
  TripleBuffer<GuidancePath> path;      ///< writer: planner, reader: loop
  Seqlock<IkSnapshot> ik;               ///< writer: IK arbitration, reader: loop
  Seqlock<SetPointSnapshot> set_point;  ///< writer: loop, reader: IK
};

}  // namespace ctr::haptics
