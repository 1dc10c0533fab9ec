#pragma once
// A planned path as its consumers take it (APP.md 2, guided mode), one conversion each, all from
// the plan's smoothed samples: the guidance route (per sample its tip and joint values: the
// IK's warm starts and J_damp's reference; the deterministic engine's and the headless
// follower's), the IK pool's GuidancePath (the route resampled to core::kMaxPathSamples) and
// the haptic loop's GuidancePath snapshot (the samples, for the GVF), published through the
// loop's triple buffer by whoever owns the loop. Conversions only: no threads, no state.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ctr/core/snapshots.h"
#include "ctr/kinematics/robot_model.h"
#include "ctr/planner/planner.h"

namespace ctr::session {

/// A robot configuration as the planner takes it (a query's start): phi and alpha^T as given,
/// alpha^B and the tip (world, through X_WB) from one tip-to-base shape pass at arc_step.
/// `plan`'s start, the task tests' legs; the engine's robot of record has these already.
planner::Configuration plannerConfiguration(const kinematics::RobotModel& robot,
                                            const Eigen::Isometry3d& X_WB,
                                            const Eigen::VectorXd& phi,
                                            const Eigen::VectorXd& alpha_tip, double arc_step);

/// A guidance route: set-point positions (world [m]) in order, and per position the joint
/// values [phi, alpha^T] of the path there (may be empty: no guidance warm starts).
struct GuidanceRoute {
  std::vector<Eigen::Vector3d> p_W;
  std::vector<Eigen::VectorXd> q_warm;
};

/// The plan's route: its smoothed samples with their joint values (empty when the plan found
/// nothing).
GuidanceRoute routeFromPlan(const planner::PlanResult& plan, int num_sections, int num_tubes);

/// The headless follower's route (`plan --follow`, the task tests): from the robot's tip
/// (joint values q_start = [phi, alpha^T], num_sections of phi) onto the plan's route, and from
/// its end to the target p_WT itself (the path ends within d^T,thres of it; warm start: the
/// last sample's).
GuidanceRoute followRouteFromPlan(const planner::PlanResult& plan, int num_sections,
                                  const Eigen::VectorXd& q_start,
                                  const Eigen::Vector3d& p_WTip_start, const Eigen::Vector3d& p_WT);

/// The IK pool's guidance from a route with joint values: the route resampled evenly by index
/// to at most core::kMaxPathSamples (first and last kept). Null when the route is empty.
std::shared_ptr<const core::GuidancePath> ikGuidance(const GuidanceRoute& route, std::uint64_t id,
                                                     double t_s, bool follow, bool approaching);

/// The loop's snapshot: the smoothed samples (resampled evenly when there are more than
/// core::kMaxPathSamples), with the given id and flags; no joint values (n_q = 0). n = 0 when
/// the plan found nothing.
void hapticsGuidance(const planner::PlanResult& plan, std::uint64_t id, double t_s, bool follow,
                     core::GuidancePath& out);

}  // namespace ctr::session
