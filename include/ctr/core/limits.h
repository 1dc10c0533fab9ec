#pragma once
// Capacity limits of the fixed-size values that cross module and thread boundaries (the core
// snapshots, roadmap files and vertices, planner samples): one definition for every module.
// The kinematics module computes for more tubes internally (src/kinematics/pass_core.h); these
// bound what is stored and exchanged.

namespace ctr::core {

/// Most sections a snapshot, a roadmap file or a planner sample holds.
inline constexpr int kMaxSections = 8;
/// Most tubes a snapshot, a roadmap file or a planner sample holds.
inline constexpr int kMaxTubes = 8;
/// Most joints: q = [phi (sections), alpha^T (tubes)].
inline constexpr int kMaxJoints = kMaxSections + kMaxTubes;

}  // namespace ctr::core
