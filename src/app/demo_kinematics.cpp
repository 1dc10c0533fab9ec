// The kinematics part of `ctrguide demo`: representative configurations of the default robot
// (embedded, so no file is needed): tip, S, d_sta and stability printed, the centre lines in
// demo_shapes.csv and a summary in demo_summary.json.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/config/robot_file.h"
#include "demo.h"

namespace ctr::app {
namespace {

/// A demo configuration: every section at the same fraction of its phi_max, base angles per
/// tube innermost first (missing tubes 0). Angles are chosen for the default robot (tubes zc,
/// fc, vc_inner, vc_outer).
struct DemoConfig {
  const char* name;
  double extension;  // fraction of phi_max, every section
  std::vector<double> alpha_deg;
};

const std::vector<DemoConfig>& demoConfigs() {
  static const std::vector<DemoConfig> configs = {
      {"retracted", 0.0, {0, 0, 0, 0}},
      {"quarter extended", 0.25, {0, 0, 0, 0}},
      {"half extended", 0.5, {0, 0, 0, 0}},
      {"fully extended", 1.0, {0, 0, 0, 0}},
      {"full / FC turned 90 deg", 1.0, {0, 90, 0, 0}},
      {"full / VC pair 90 deg apart", 1.0, {0, 0, 45, -45}},
      {"full / VC pair opposed", 1.0, {0, 0, 90, -90}},
      {"half / all turned", 0.5, {30, -60, 120, 45}},
  };
  return configs;
}

std::ofstream openOut(const std::filesystem::path& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path.string());
  return f;
}

}  // namespace

int runKinematicsDemo(const std::string& robot, const std::string& out) {
  std::shared_ptr<const kinematics::RobotModel> model;
  std::string source = robot;
  try {
    if (robot.empty()) {
      model = config::loadDefaultRobot();
      source = "embedded config/robots/paper-table2.yaml";
    } else {
      model = config::loadRobotFile(robot);
    }
  } catch (const config::ConfigError& e) {
    throw UsageError{e.what()};
  }
  const std::filesystem::path dir(out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw UsageError{"--out: cannot create directory '" + out + "'" +
                     (ec ? ": " + ec.message() : std::string())};
  }

  std::printf("CTRGuide demo: robot %s (%d tubes, %d sections, %d DoF) from %s\n",
              model->name().c_str(), model->numTubes(), model->numSections(), model->numJoints(),
              source.c_str());
  std::printf("%-28s %-30s %10s %12s  %s\n", "configuration", "tip x, y, z [mm]", "S",
              "d_sta [deg]", "verdict");

  std::ofstream csv = openOut(dir / "demo_shapes.csv");
  csv << "config,name,point,s_m,x_m,y_m,z_m,radius_m\n";
  std::string json = "{\n  \"robot\": " + jsonString(model->name()) +
                     ",\n  \"source\": " + jsonString(source) +
                     ",\n  \"shapes_csv\": \"demo_shapes.csv\",\n  \"configurations\": [\n";

  kinematics::ConfigurationRequest req;
  kinematics::KinematicsData data(*model, req.arc_step);
  int failures = 0;
  char buf[256];
  for (std::size_t c = 0; c < demoConfigs().size(); ++c) {
    const DemoConfig& cfg = demoConfigs()[c];
    Eigen::VectorXd phi(model->numSections());
    for (int k = 0; k < model->numSections(); ++k)
      phi[k] = cfg.extension * model->section(k).phi_max;
    req.s_end = model->tubeEndsFromPhi(phi);
    req.alpha = Eigen::VectorXd::Zero(model->numTubes());
    for (int i = 0; i < model->numTubes() && i < static_cast<int>(cfg.alpha_deg.size()); ++i) {
      req.alpha[i] = cfg.alpha_deg[i] * kDeg;
    }
    checkPlacement(*model, req.s_end);
    const kinematics::ConfigurationSolution r = kinematics::solveConfiguration(*model, req, data);
    const bool ok = r.bvp.converged;
    failures += ok ? 0 : 1;

    std::string verdict;
    if (!ok) {
      verdict = "no equilibrium found";
    } else {
      verdict = r.stability.stable ? "stable" : "UNSTABLE";
      verdict +=
          r.bvp.unique ? ", unique root" : ", " + std::to_string(r.bvp.roots_found) + " roots";
      if (r.bvp.start_index > 0) verdict += " (restart " + std::to_string(r.bvp.start_index) + ")";
    }
    std::snprintf(buf, sizeof buf, "%8.3f, %8.3f, %8.3f", data.p_BTip.x() * 1e3,
                  data.p_BTip.y() * 1e3, data.p_BTip.z() * 1e3);
    std::printf("%-28s %-30s %10.4g %12.3f  %s\n", cfg.name, ok ? buf : "-", ok ? data.S : NAN,
                ok ? r.stability.d_sta / kDeg : NAN, verdict.c_str());

    if (ok) {
      for (int p = 0; p < data.num_points; ++p) {
        std::snprintf(buf, sizeof buf, "%zu,\"%s\",%d,%.10g,%.10g,%.10g,%.10g,%.10g\n", c, cfg.name,
                      p, data.s[p], data.p_BC[p].x(), data.p_BC[p].y(), data.p_BC[p].z(),
                      data.radius[p]);
        csv << buf;
      }
    }
    const double nan = std::nan("");
    json += std::string(c ? ",\n" : "") + "    {\"name\": " + jsonString(cfg.name) +
            ", \"phi_m\": " + jsonArray(phi) + ", \"alpha_base_rad\": " + jsonArray(req.alpha) +
            ",\n     \"alpha_tip_rad\": " + jsonArray(data.alpha_tip) +
            ", \"tip_m\": " + (ok ? jsonArray(data.p_BTip) : "null") +
            ",\n     \"S\": " + jsonNumber(ok ? data.S : nan) +
            ", \"d_sta_deg\": " + jsonNumber(ok ? r.stability.d_sta / kDeg : nan) +
            ", \"stable\": " + (ok && r.stability.stable ? "true" : "false") +
            ", \"converged\": " + (ok ? "true" : "false") +
            ", \"unique\": " + (r.bvp.unique ? "true" : "false") +
            ", \"points\": " + std::to_string(ok ? data.num_points : 0) + "}";
  }
  json += "\n  ],\n  \"arc_step_m\": " + jsonNumber(req.arc_step) +
          ",\n  \"failures\": " + std::to_string(failures) + "\n}\n";
  openOut(dir / "demo_summary.json") << json;
  csv.close();
  if (!csv) throw std::runtime_error("cannot write " + (dir / "demo_shapes.csv").string());

  std::printf("wrote %s and %s\n", (dir / "demo_shapes.csv").string().c_str(),
              (dir / "demo_summary.json").string().c_str());
  std::printf(
      "S = det(d alpha_base / d alpha_tip) > 0: locally stable; d_sta >= 0: stable by the "
      "paper's measure (SPEC 1.4)\n");
  return failures;
}

}  // namespace ctr::app
