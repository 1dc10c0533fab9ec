#pragma once
// A scene: robot, anatomy, base pose, targets and thresholds (config/scenes/*.yaml).
// CONTRACT shared with the roadmap, IK and haptics modules: extend, do not break.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ctr/anatomy/anatomy.h"
#include "ctr/core/bad_input.h"
#include "ctr/core/thresholds.h"
#include "ctr/core/units.h"
#include "ctr/kinematics/robot_model.h"

namespace ctr::scene {

/// Acceptance thresholds of (7) and discretisations (SI).
struct Thresholds {
  double d_col = core::kDColThreshold;          ///< d_col^thres [m]
  double d_sta = core::kDStaThreshold;          ///< d_sta^thres [rad]
  double arc_step_fk = 1e-3;                    ///< eps_Arc,FK [m]
  double arc_step_sta = 2e-3;                   ///< eps_Arc,Sta [m]
  double angle_step_sta = core::degToRad(1.0);  ///< eps_alpha,Sta [rad]
  double lattice_step = 1e-3;                   ///< eps_Lat [m]
  /// Margin of (1) (`margin: guaranteed | paper`): SPEC 2's guaranteed eps_Arc/2 + eps_Lat/sqrt(3)
  /// by default, the paper's ||0.5 [eps_Arc, eps_Lat]|| for comparison with its figures.
  anatomy::MarginRule margin = anatomy::MarginRule::kGuaranteed;
};

struct Scene {
  std::string name;
  std::string source;  ///< file it came from, or "<embedded default>"
  std::shared_ptr<const kinematics::RobotModel> robot;
  std::shared_ptr<const anatomy::Anatomy> anatomy;
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();  ///< robot base in world [m]
  std::vector<Eigen::Vector3d> targets_W;                  ///< ordered task targets [m]
  /// Start configuration of the task: phi per section [m], tip angles alpha^T per tube [rad]
  /// (`start:` in the file; default retracted: zeros). Not part of the hash (roadmaps do not
  /// depend on it).
  Eigen::VectorXd start_phi, start_alpha_tip;
  Thresholds thresholds;
  /// gamma_phi schedule of (5) a roadmap build of this scene uses when none is given
  /// (`roadmap: gamma_phi:` in the file); empty: the builder's default. Not part of the hash
  /// (the schedule is part of a build's request, not of the vertices' validity).
  std::vector<double> roadmap_gammas;
  /// Edge rule of a roadmap build (`roadmap: edges:`, "mutual" or "union"); empty: the builder's.
  std::string roadmap_edges;
  /// Hash of everything that changes roadmap validity (robot, anatomy, X_WB, thresholds).
  std::uint64_t hash = 0;
};

/// A scene file that cannot be used (unknown key, wrong type, out of range, unreadable): the
/// message names the file, the line, the key and the reason; `ctrguide` exits 2 for it.
class SceneFileError : public std::runtime_error, public core::BadInput {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads and validates a scene file; throws SceneFileError naming file, key and reason.
Scene loadScene(const std::string& path);
/// The embedded default scene: the paper's robot in a procedurally generated hydrocephalic
/// ventricle; needs no file outside the project.
Scene defaultScene();

/// The robot of a scene file (its `robot:` entry) without the anatomy, base or targets: seconds
/// cheaper than loadScene, for checking a configuration's arguments before the scene is built.
/// Throws SceneFileError as loadScene does for the file, its YAML and the robot entry.
std::shared_ptr<const kinematics::RobotModel> loadSceneRobot(const std::string& path);
/// The embedded default scene's robot (defaultScene().robot, without the anatomy).
std::shared_ptr<const kinematics::RobotModel> defaultSceneRobot();
/// Parses and validates scene YAML text. name_for_errors stands for the file in messages;
/// relative mesh and robot paths resolve against base_dir. Schema: config/scenes/README.md.
Scene loadSceneText(const std::string& text, const std::string& name_for_errors,
                    const std::string& base_dir);
/// The text of config/scenes/default.yaml as it was when this library was built.
std::string_view defaultSceneText();

/// Base pose from a position [m], the sheath direction (z_B, any length) and a roll about it
/// [rad]; roll 0 puts x_B along the part of world +z (superior) orthogonal to z_B.
Eigen::Isometry3d basePose(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_W, double roll);

/// d_col options of the scene: eps_Arc,FK, the scene's margin rule, and (with early_exit) the
/// d_col threshold as early exit.
anatomy::CollisionOptions collisionOptions(const Thresholds& thresholds, bool early_exit = true);

/// Acceptance (7): d_col >= d_col^thres and d_sta >= d_sta^thres (SI).
inline bool accepted(const Thresholds& t, double d_col, double d_sta) {
  return d_col >= t.d_col && d_sta >= t.d_sta;
}

/// Hash of robot, anatomy, X_WB and thresholds (what Scene::hash holds).
std::uint64_t sceneHash(const Scene& scene);

}  // namespace ctr::scene
