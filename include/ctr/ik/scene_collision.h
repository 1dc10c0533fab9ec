#pragma once
// The IK's collision evaluator on a real anatomy (ctr_anatomy's d_col (1)), and an IK problem
// made from a scene. Available when ctr_ik was built with the scene module (CTR_IK_HAS_SCENE).

#include <memory>

#include <Eigen/Geometry>

#include "ctr/anatomy/anatomy.h"
#include "ctr/ik/cost.h"
#include "ctr/scene/scene.h"

namespace ctr::ik {

/// d_col of the centre line against an anatomy, robot base at X_WB. Thread safe.
class SceneCollision final : public CollisionEvaluator {
 public:
  SceneCollision(std::shared_ptr<const anatomy::Anatomy> anatomy, const Eigen::Isometry3d& X_WB,
                 const anatomy::CollisionOptions& options);
  double distance(const kinematics::KinematicsData& shape) const override;

 private:
  std::shared_ptr<const anatomy::Anatomy> anatomy_;
  Eigen::Isometry3d X_WB_;
  anatomy::CollisionOptions options_;
};

/// IK problem of a scene: its robot, anatomy and base pose; params as given (Table V by
/// default; the IK discretisation of SPEC 6, not the scene's roadmap thresholds).
std::shared_ptr<const IkProblem> makeSceneProblem(const scene::Scene& scene,
                                                  const CostParams& params = {});

}  // namespace ctr::ik
