#pragma once
// The task tests' step (task_e2e_test, authors_task_test): from the robot's configuration q,
// plan to a target on the roadmap and, when a path is found, follow it with the IK and the
// rate-limited robot (session/follow.h), the route being the robot's tip, the path's samples
// (their joint values as warm starts) and the target itself.
#include <gtest/gtest.h>

#include <memory>

#include "ctr/ik/scene_collision.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#include "ctr/session/follow.h"
#include "ctr/session/guidance.h"

namespace ctr::session::test {

/// The scene's start configuration [phi, alpha^T].
inline Eigen::VectorXd startConfiguration(const scene::Scene& s) {
  Eigen::VectorXd q(s.robot->numSections() + s.robot->numTubes());
  q << s.start_phi, s.start_alpha_tip;
  return q;
}

/// Whether every vertex of the plan passes (7) again when re-evaluated with the scene's
/// thresholds (the first that does not, named).
inline ::testing::AssertionResult pathVerticesPass7(const scene::Scene& s,
                                                    const roadmap::Roadmap& rm,
                                                    const planner::PlanResult& plan) {
  const auto evaluator = roadmap::sceneProblem(s).make_evaluator();
  const roadmap::AcceptThresholds thr = roadmap::sceneThresholds(s);
  for (std::uint32_t v : plan.path_vertices) {
    roadmap::VertexRecord again;
    Eigen::VectorXd phi = rm.phi(v), alpha = rm.alphaTip(v);
    if (!evaluator->evaluate(phi.data(), alpha.data(), thr, again)) {
      return ::testing::AssertionFailure() << "path vertex " << v << " fails (7)";
    }
  }
  return ::testing::AssertionSuccess();
}

struct PlanFollow {
  planner::PlanResult plan;
  FollowResult follow;  ///< empty unless the plan was found
};

inline PlanFollow planAndFollow(const planner::Planner& planner,
                                const std::shared_ptr<const ik::IkProblem>& problem,
                                const Eigen::Vector3d& target, const Eigen::VectorXd& q,
                                const FollowOptions& options) {
  const int ns = problem->robot->numSections(), nt = problem->robot->numTubes();
  // The start as the planner takes it, at the IK's shape step (eps_Arc,FK).
  const planner::Configuration start = plannerConfiguration(
      *problem->robot, problem->X_WB, q.head(ns), q.tail(nt), problem->params.arc_step_fk);
  const Eigen::Vector3d tip = start.p_WTip;
  PlanFollow out;
  out.plan = planner.plan(start, target);
  if (out.plan.status != planner::PlanStatus::kFound) return out;
  const GuidanceRoute route = followRouteFromPlan(out.plan, ns, q, tip, target);
  out.follow = followRoute(problem, route, q, options);
  return out;
}

}  // namespace ctr::session::test
