// `ctrguide ik`: one-shot inverse kinematics. Runs the IK pool (all its optimisers racing, with
// arbitration (14)) for a fixed set-point in a scene for a time budget and prints the result:
// status, tip, error, clearance, stability margin, actuator command.
// Compiles to nothing when ctr_ik is not part of the build (CTR_HAS_IK comes from ctr_ik).
#ifdef CTR_HAS_IK
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/ik/cold_start.h"
#include "ctr/ik/cost.h"
#include "ctr/ik/pool.h"
#include "ctr/kinematics/tip_to_base.h"
#include "task_target.h"
#ifdef CTR_IK_HAS_SCENE
#include "ctr/ik/scene_collision.h"
#include "ctr/scene/scene.h"
#else
#include "ctr/config/robot_file.h"
#endif

namespace ctr::app {
namespace {

struct IkOptions {
  std::string scene;
  std::string target_mm;
  int target_index = kTargetNotGiven;  // 1-based (task_target.h)
  std::string from_phi_mm, from_alpha_deg;
  bool from_tip_angles = false;
  double time_ms = 200;
  int threads = 0;
  bool json = false;
};

void runIk(const IkOptions& o) {
  // What needs no scene is checked before the (seconds-long) anatomy is built.
  if (!o.target_mm.empty() && o.target_index != kTargetNotGiven)
    throw UsageError{"--target-index and --target-mm exclude each other"};
  if (o.target_mm.empty() && o.target_index == kTargetNotGiven)
    throw UsageError{"--target-mm (or --target-index) is required"};
  Eigen::VectorXd target(3);
  if (!o.target_mm.empty())
    target = parseVector("--target-mm", o.target_mm, 3, "x,y,z in the scene's world frame", 1e-3);
  if (!(o.time_ms > 0) || o.time_ms > 600000)
    throw UsageError{"--time-ms: expected a budget in (0, 600000] ms"};
  if (o.from_tip_angles && o.from_alpha_deg.empty())
    throw UsageError{"--from-tip-angles needs --from-alpha-deg"};

  std::shared_ptr<const ik::IkProblem> problem;
  std::string scene_name;
  std::vector<Eigen::Vector3d> scene_targets;
#ifdef CTR_IK_HAS_SCENE
  try {
    const scene::Scene sc = o.scene.empty() ? scene::defaultScene() : scene::loadScene(o.scene);
    problem = ik::makeSceneProblem(sc);
    scene_name = sc.name;
    scene_targets = sc.targets_W;
  } catch (const std::runtime_error& e) {
    throw UsageError{std::string("--scene: ") + e.what()};
  }
#else
  if (!o.scene.empty()) throw UsageError{"--scene: this ctrguide was built without ctr_scene"};
  auto p = std::make_shared<ik::IkProblem>();
  p->robot = config::loadDefaultRobot();
  p->collision = std::make_shared<ik::NoCollision>();
  problem = p;
  scene_name = "<no anatomy>";
#endif
  const kinematics::RobotModel& model = *problem->robot;
  const int ns = model.numSections(), nt = model.numTubes();
  if (o.target_index != kTargetNotGiven) {
    target = scene_targets[taskTargetIndex("--target-index", o.target_index, scene_targets.size())];
  }

  // Start: --from-phi-mm / --from-alpha-deg, else the cold-start search from the default start.
  Eigen::VectorXd q0 = ik::defaultStart(model);
  if (!o.from_phi_mm.empty()) {
    q0.head(ns) =
        parseVector("--from-phi-mm", o.from_phi_mm, ns, "one per section, innermost first", 1e-3);
    const std::string why = model.checkPhi(q0.head(ns));
    if (!why.empty()) throw UsageError{"--from-phi-mm: " + why};
  }
  if (!o.from_alpha_deg.empty()) {
    const Eigen::VectorXd a = parseVector("--from-alpha-deg", o.from_alpha_deg, nt,
                                          "one per tube, innermost first", kDeg);
    if (o.from_tip_angles) {
      q0.tail(nt) = a;
    } else {
      // Base (actuator) angles: the stable equilibrium's tip angles (SPEC 1.3).
      kinematics::KinematicsData kd(model, problem->params.arc_step_fk);
      kinematics::BvpOptions bo;
      bo.arc_step = problem->params.arc_step_fk;
      const Eigen::VectorXd s_end = model.tubeEndsFromPhi(q0.head(ns));
      const kinematics::BvpResult r =
          kinematics::solveBaseToTip(model, s_end, a, Eigen::VectorXd(), bo, kd);
      if (!r.converged)
        throw UsageError{"--from-alpha-deg: no equilibrium found for these base angles"};
      q0.tail(nt) = kd.alpha_tip;
    }
  }
  // The default start may be unsafe in a scene: without a given start, the cold-start search.
  if (o.from_phi_mm.empty() && o.from_alpha_deg.empty()) q0 = ik::coldStart(*problem, target, q0).q;

  ik::SolveOptions so;
  so.time_s = o.time_ms * 1e-3;
  so.num_threads = o.threads;
  const ik::SolveResult r = ik::solveOnce(problem, target, q0, so);
  long evals = 0;
  for (const ik::OptimizerStats& s : r.stats.optimizers) evals += s.evaluations;
  const Eigen::VectorXd phi_mm = r.q.head(ns) * 1e3;
  const Eigen::VectorXd alpha_tip = r.q.tail(nt);

  if (o.json) {
    std::printf("{\n");
    std::printf("  \"status\": %s,\n", jsonString(ik::toString(r.status)).c_str());
    std::printf("  \"scene\": %s,\n", jsonString(scene_name).c_str());
    std::printf("  \"target_m\": %s,\n", jsonArray(target).c_str());
    std::printf("  \"tip_m\": %s,\n", jsonArray(r.eval.p_WTip).c_str());
    std::printf("  \"error_mm\": %s,\n", jsonNumber(r.eval.error * 1e3).c_str());
    std::printf("  \"d_col_mm\": %s,\n", jsonNumber(r.eval.d_col * 1e3).c_str());
    std::printf("  \"d_sta_deg\": %s,\n", jsonNumber(r.eval.d_sta / kDeg).c_str());
    std::printf("  \"alpha_base_rad\": %s,\n", jsonArray(r.alpha_base).c_str());
    std::printf("  \"alpha_tip_rad\": %s,\n", jsonArray(alpha_tip).c_str());
    std::printf("  \"phi_mm\": %s,\n", jsonArray(phi_mm).c_str());
    std::printf("  \"cost\": %s,\n", jsonNumber(r.eval.cost).c_str());
    std::printf("  \"elapsed_ms\": %s,\n", jsonNumber(r.elapsed_s * 1e3).c_str());
    std::printf("  \"evaluations\": %ld,\n", evals);
    std::printf("  \"improvements\": %ld\n", r.stats.improvements);
    std::printf("}\n");
  } else {
    std::printf("status      %s\n", ik::toString(r.status));
    std::printf("scene       %s\n", scene_name.c_str());
    std::printf("tip         %.4f %.4f %.4f mm (target %.4f %.4f %.4f mm)\n",
                r.eval.p_WTip[0] * 1e3, r.eval.p_WTip[1] * 1e3, r.eval.p_WTip[2] * 1e3,
                target[0] * 1e3, target[1] * 1e3, target[2] * 1e3);
    std::printf("error       %.5f mm\n", r.eval.error * 1e3);
    std::printf("d_col       %.3f mm\n", r.eval.d_col * 1e3);
    std::printf("d_sta       %.3f deg\n", r.eval.d_sta / kDeg);
    std::printf("phi         ");
    for (int k = 0; k < ns; ++k) std::printf("%.4f ", phi_mm[k]);
    std::printf("mm\nalpha_base  ");
    for (int i = 0; i < nt; ++i) std::printf("%.4f ", r.alpha_base[i] / kDeg);
    std::printf("deg\nalpha_tip   ");
    for (int i = 0; i < nt; ++i) std::printf("%.4f ", alpha_tip[i] / kDeg);
    std::printf("deg\nsolve       %.1f ms, %ld evaluations, %ld improvements\n", r.elapsed_s * 1e3,
                evals, r.stats.improvements);
  }
  exitCode() = 0;
}

const CommandRegistrar kRegisterIk("ik", [](CLI::App& root) {
  auto opts = std::make_shared<IkOptions>();
  CLI::App* sub = root.add_subcommand(
      "ik",
      "One-shot inverse kinematics: races the IK pool's optimisers (SPEC 6) for a fixed target "
      "and prints the safest cheapest configuration found (cost (11), Table V). Exit code 0 "
      "solved (see status: converged, approximate or unsafe), 2 bad input.");
  sub->add_option("--scene", opts->scene, "scene YAML file (default: the embedded default scene)");
  sub->add_option("--target-mm", opts->target_mm,
                  "target tip position X,Y,Z in the world frame [mm]");
  sub->add_option("--target-index", opts->target_index,
                  "instead of --target-mm: the scene's task target I (1-based)");
  sub->add_option(
      "--from-phi-mm", opts->from_phi_mm,
      "start: extension of each section, innermost first [mm] (default 35% of phi_max)");
  sub->add_option("--from-alpha-deg", opts->from_alpha_deg,
                  "start: base (actuator) angle of each tube, innermost first [deg] (default 0); "
                  "tip angles with --from-tip-angles");
  sub->add_flag("--from-tip-angles", opts->from_tip_angles,
                "--from-alpha-deg gives tip angles alpha^T (no base-to-tip solve)");
  sub->add_option("--time-ms", opts->time_ms, "time budget [ms]; ends early once converged")
      ->capture_default_str();
  sub->add_option("--threads", opts->threads, "solver threads (0: all cores but one)")
      ->capture_default_str();
  sub->add_flag("--json", opts->json, "print JSON (SI units unless a key names mm or deg)");
  sub->callback([opts] { runIk(*opts); });
});

}  // namespace
}  // namespace ctr::app

#endif  // CTR_HAS_IK
