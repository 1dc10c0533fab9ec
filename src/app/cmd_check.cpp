// `ctrguide check`: one configuration against a scene: d_col (1), d_sta (4), whether the whole
// centre line lies in the free space, and the acceptance decision (7).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/scene/acceptance.h"
#include "ctr/scene/scene.h"

namespace ctr::app {
namespace {

struct CheckOptions {
  std::string scene;
  ConfigurationFlags configuration;
  bool json = false;
};

void runCheck(const CheckOptions& o) {
  // The configuration is checked against the scene's robot before the (seconds-long) anatomy
  // is built: a bad argument is refused at once.
  kinematics::ConfigurationRequest req;
  scene::Scene s;
  try {
    parseConfiguration(
        o.scene.empty() ? *scene::defaultSceneRobot() : *scene::loadSceneRobot(o.scene),
        o.configuration, req);
    s = o.scene.empty() ? scene::defaultScene() : scene::loadScene(o.scene);
  } catch (const std::runtime_error& e) {
    throw UsageError{e.what()};
  }
  const kinematics::RobotModel& model = *s.robot;
  req.arc_step = s.thresholds.arc_step_fk;

  kinematics::KinematicsData data(model, req.arc_step);
  const kinematics::ConfigurationSolution r = kinematics::solveConfiguration(model, req, data);
  const scene::Thresholds& t = s.thresholds;
  scene::AcceptanceCheck c;
  c.d_col = c.d_sta = std::nan("");
  if (r.bvp.converged) c = scene::checkAcceptance(s, req.s_end, r, data);
  const Eigen::Vector3d tip_W = s.X_WB * data.p_BTip;
  if (o.json) {
    std::printf("{\n  \"scene\": %s,\n  \"source\": %s,\n", jsonString(s.name).c_str(),
                jsonString(s.source).c_str());
    std::printf("  \"converged\": %s,\n", r.bvp.converged ? "true" : "false");
    std::printf("  \"tip_W_mm\": %s,\n", r.bvp.converged ? jsonArray(tip_W * 1e3).c_str() : "null");
    std::printf("  \"d_col_mm\": %s,\n  \"d_col_threshold_mm\": %s,\n",
                jsonNumber(c.d_col * 1e3).c_str(), jsonNumber(t.d_col * 1e3).c_str());
    std::printf("  \"d_sta_deg\": %s,\n  \"d_sta_threshold_deg\": %s,\n",
                jsonNumber(c.d_sta / kDeg).c_str(), jsonNumber(t.d_sta / kDeg).c_str());
    std::printf("  \"inside\": %s,\n  \"outside_points\": %d,\n  \"centre_line_points\": %d,\n",
                c.inside ? "true" : "false", c.outside_points, data.num_points);
    std::printf("  \"accepted\": %s\n}\n", c.accepted ? "true" : "false");
  } else {
    std::printf("scene       %s (%s)\n", s.name.c_str(), s.source.c_str());
    if (!r.bvp.converged) {
      std::printf("solver      did not converge: no equilibrium, nothing to check\n");
    } else {
      std::printf("tip (world) %.3f, %.3f, %.3f mm\n", tip_W.x() * 1e3, tip_W.y() * 1e3,
                  tip_W.z() * 1e3);
      std::printf("d_col       %.3f mm (threshold %.3g mm)\n", c.d_col * 1e3, t.d_col * 1e3);
      std::printf("d_sta       %.3f deg (threshold %.3g deg)\n", c.d_sta / kDeg, t.d_sta / kDeg);
      std::printf("inside      %s (%d of %d centre-line points outside the free space)\n",
                  c.inside ? "yes" : "no", c.outside_points, data.num_points);
      std::printf("accepted    %s (7: d_col >= threshold and d_sta >= threshold)\n",
                  c.accepted ? "yes" : "no");
    }
  }
  std::fflush(stdout);
  if (!r.bvp.converged) exitCode() = 1;
}

const CommandRegistrar kRegisterCheck("check", [](CLI::App& root) {
  auto opts = std::make_shared<CheckOptions>();
  CLI::App* sub = root.add_subcommand(
      "check",
      "One configuration against a scene: d_col (mm), d_sta (deg), inside/outside and the "
      "acceptance "
      "decision (7). Lists are comma separated, innermost first. Exit code 0 checked (accepted or "
      "not), 1 no equilibrium found, 2 bad input.");
  sub->add_option("--scene", opts->scene, "scene YAML file (default: the embedded default scene)");
  addConfigurationFlags(sub, opts->configuration);
  sub->add_flag("--json", opts->json, "print JSON: d_col_mm, d_sta_deg, inside, accepted, ...");
  sub->callback([opts] { runCheck(*opts); });
});

}  // namespace
}  // namespace ctr::app
