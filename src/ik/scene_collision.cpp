// Collision evaluator on the scene's anatomy.
#include "ctr/ik/scene_collision.h"

#include <limits>
#include <stdexcept>

namespace ctr::ik {

SceneCollision::SceneCollision(std::shared_ptr<const anatomy::Anatomy> anatomy,
                               const Eigen::Isometry3d& X_WB,
                               const anatomy::CollisionOptions& options)
    : anatomy_(std::move(anatomy)), X_WB_(X_WB), options_(options) {}

double SceneCollision::distance(const kinematics::KinematicsData& shape) const {
  if (!anatomy_) return std::numeric_limits<double>::infinity();
  return anatomy::collisionDistance(*anatomy_, X_WB_, shape, options_);
}

std::shared_ptr<const IkProblem> makeSceneProblem(const scene::Scene& scene,
                                                  const CostParams& params) {
  if (!scene.robot) throw std::invalid_argument("scene '" + scene.name + "' has no robot");
  auto p = std::make_shared<IkProblem>();
  p->robot = scene.robot;
  p->X_WB = scene.X_WB;
  p->params = params;
  if (scene.anatomy) {
    anatomy::CollisionOptions co = scene::collisionOptions(scene.thresholds, false);
    co.arc_step = params.arc_step_fk;  // the IK's eps_Arc,FK (Table V), not the roadmap's
    p->collision = std::make_shared<SceneCollision>(scene.anatomy, scene.X_WB, co);
  } else {
    p->collision = std::make_shared<NoCollision>();
  }
  return p;
}

}  // namespace ctr::ik
