#pragma once
// The haptic loop's three channels (HapticChannels; the hand-over mechanisms are handover.h).
// The values exchanged with the 1 kHz haptic loop are the core contract
// (include/ctr/core/snapshots.h: GuidancePath, IkSnapshot, SetPointSnapshot, shared with the IK
// pool and the planner); this header names them in ctr::haptics and bundles the loop's three
// channels.
//
//   planner -> loop : GuidancePath     through TripleBuffer<GuidancePath>  (HapticChannels::path)
//   IK      -> loop : IkSnapshot       through Seqlock<IkSnapshot>         (HapticChannels::ik)
//   loop    -> IK   : SetPointSnapshot through Seqlock<SetPointSnapshot>
//   (HapticChannels::set_point)

#include "ctr/core/snapshots.h"
#include "ctr/haptics/handover.h"

namespace ctr::haptics {

using core::GuidancePath;
using core::IkSnapshot;
using core::kMaxJoints;
using core::kMaxPathSamples;
using core::kModeArmed;
using core::kModeClutch;
using core::kModeFault;
using core::kModeFollow;
using core::kModeForbidden;
using core::kModeGuidance;
using core::monotonicSeconds;
using core::SetPointMode;
using core::SetPointSnapshot;
using core::Vec3;

/// The three channels, owned by whoever wires the threads together (the app); shared by
/// reference. Allocate with std::make_unique (the path's triple buffer is ~1.9 MB).
struct HapticChannels {
  TripleBuffer<GuidancePath> path;      ///< writer: planner, reader: loop
  Seqlock<IkSnapshot> ik;               ///< writer: IK arbitration, reader: loop
  Seqlock<SetPointSnapshot> set_point;  ///< writer: loop, reader: IK
};

}  // namespace ctr::haptics
