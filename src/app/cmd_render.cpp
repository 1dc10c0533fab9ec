// `ctrguide render`: one picture of one configuration in a scene, off-screen (OSMesa: no display
// needed). Configuration flags as in `ctrguide check`; without them the scene's start.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/render/renderer.h"
#include "ctr/render/scene_frames.h"
#include "ctr/scene/scene.h"
#include "pictures.h"
#include "task_target.h"

namespace ctr::app {
namespace {

struct RenderCli {
  std::string scene;
  ConfigurationFlags configuration;
  std::string set_point_mm;
  int target_index = kTargetNotGiven;  // 1-based (task_target.h)
  std::string png;
  PictureOptions picture;
};

void runRender(const RenderCli& o) {
  if (o.png.empty()) throw UsageError{"--png: required (the picture to write)"};
  const render::RendererOptions ro = rendererOptions(o.picture);
  render::ConfigurationFrameOptions fo;
  fo.camera = cameraKind(o.picture);
  if (!o.set_point_mm.empty()) {
    fo.set_point_W = parseVector("--set-point-mm", o.set_point_mm, 3, "x,y,z in the world", 1e-3);
  }
  // A given configuration is checked against the scene's robot before the (seconds-long)
  // anatomy is built: a bad argument is refused at once.
  kinematics::ConfigurationRequest req;
  scene::Scene s;
  try {
    if (o.configuration.given()) {
      parseConfiguration(
          o.scene.empty() ? *scene::defaultSceneRobot() : *scene::loadSceneRobot(o.scene),
          o.configuration, req);
    }
    s = o.scene.empty() ? scene::defaultScene() : scene::loadScene(o.scene);
  } catch (const std::runtime_error& e) {
    throw UsageError{e.what()};
  }
  const kinematics::RobotModel& model = *s.robot;
  const int ns = model.numSections(), nt = model.numTubes();
  req.arc_step = s.thresholds.arc_step_fk;
  if (!o.configuration.given()) {
    req.s_end = model.tubeEndsFromPhi(s.start_phi);  // the scene's start
    req.alpha = s.start_alpha_tip;
    req.tip_angles = true;
    checkPlacement(model, req.s_end);
  }
  if (o.target_index != kTargetNotGiven) {
    taskTargetIndex("--target-index", o.target_index, s.targets_W.size());  // refuses 0, > N
  }
  fo.target_index = o.target_index == kTargetNotGiven ? 0 : o.target_index;  // 0: none
  fo.overlay = ro.overlay;
  kinematics::KinematicsData data(model, req.arc_step);
  const kinematics::ConfigurationSolution r = kinematics::solveConfiguration(model, req, data);
  render::Frame f;
  if (r.bvp.converged) {
    Eigen::VectorXd q(ns + nt);
    q << r.phi, data.alpha_tip;
    f = render::configurationFrame(s, q, fo);
  } else {
    std::fprintf(stderr, "render: no equilibrium for this configuration: drawing no robot\n");
    f.scene = &s;
    f.camera = fo.camera;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::unique_ptr<render::Renderer> renderer = makeRenderer(ro);
  const render::Image img = renderer->render(f);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  render::writePng(o.png, img);
  std::printf("wrote %s (%dx%d, camera %s, %s, %.0f ms with set-up)\n", o.png.c_str(), img.width,
              img.height, o.picture.camera.c_str(), renderer->glInfo().c_str(), ms);
  exitCode() = r.bvp.converged ? 0 : 1;
}

const CommandRegistrar kRegisterRender("render", [](CLI::App& root) {
  auto o = std::make_shared<RenderCli>();
  CLI::App* sub = root.add_subcommand(
      "render",
      "One picture (PNG) of a configuration in a scene, off-screen (no display needed): anatomy, "
      "robot, targets, overlay. Configuration as in `check` (default: the scene's start). Exit "
      "code 0 written, 1 no equilibrium (picture without robot) or no OpenGL, 2 bad input.");
  sub->add_option("--scene", o->scene, "scene YAML file (default: the embedded default scene)");
  addConfigurationFlags(sub, o->configuration);
  sub->add_option("--set-point-mm", o->set_point_mm, "draw a set-point at x,y,z (world) [mm]");
  sub->add_option("--target-index", o->target_index,
                  "show target I (1-based) as current and those before it as done");
  sub->add_option("--png", o->png, "the PNG to write")->required();
  addPictureOptions(sub, o->picture);
  sub->callback([o] { runRender(*o); });
});

}  // namespace
}  // namespace ctr::app
