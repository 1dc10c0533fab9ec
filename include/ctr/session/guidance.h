#pragma once
// A planned path as the two consumers take it (APP.md 2, guided mode): the IK pool's guidance
// (warm starts from the joint values of the path vertex nearest the current tip) and the haptic
// loop's GuidancePath snapshot (the smoothed samples, for the GVF), published through the
// loop's triple buffer by whoever owns the loop. Conversions only: no threads, no state.

#include <cstdint>
#include <memory>

#include "ctr/haptics/channels.h"
#include "ctr/ik/pool.h"
#include "ctr/planner/planner.h"

namespace ctr::session {

/// The IK pool's guidance: per path vertex (the first core::kMaxPathSamples) its tip (world)
/// and q = [phi, alpha^T] (n_q = the robot's joints). Null when the plan found nothing.
std::shared_ptr<const core::GuidancePath> ikGuidance(const planner::PlanResult& plan,
                                                     const planner::Planner& planner);

/// The loop's snapshot: the smoothed samples (resampled evenly when there are more than
/// core::kMaxPathSamples), with the given id and flags; no joint values (n_q = 0). n = 0 when
/// the plan found nothing.
void hapticsGuidance(const planner::PlanResult& plan, std::uint64_t id, double t_s, bool follow,
                     core::GuidancePath& out);

}  // namespace ctr::session
