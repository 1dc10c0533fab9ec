// `ctrguide fk`: forward kinematics of one configuration of a robot file, with the elastic
// stability measures (S = det J_TB and the paper's d_sta), as text or JSON.
#include "cmd_fk.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "ctr/config/robot_file.h"

namespace ctr::app {
namespace {

struct FkOptions {
  std::string robot;
  std::string beta_mm, phi_mm, alpha_deg;
  bool tip_angles = false;
  std::string arc_step_mm = "1";
  bool json = false;
};

std::string joined(const Eigen::VectorXd& v, double scale, const char* fmt) {
  std::string out;
  char buf[64];
  for (int i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, fmt, v[i] * scale);
    out += (i ? ", " : "") + std::string(buf);
  }
  return out;
}

void printText(const kinematics::RobotModel& model, const kinematics::ConfigurationRequest& req,
               const kinematics::ConfigurationSolution& r, const kinematics::KinematicsData& d) {
  std::printf("robot       %s (%d tubes, %d sections)\n", model.name().c_str(), model.numTubes(),
              model.numSections());
  std::printf("phi         %s mm\n", joined(r.phi, 1e3, "%.3f").c_str());
  std::printf("tube ends   %s mm\n", joined(req.s_end, 1e3, "%.3f").c_str());
  std::printf("alpha base  %s deg\n", joined(d.alpha_base, 1 / kDeg, "%.4f").c_str());
  std::printf("alpha tip   %s deg\n", joined(d.alpha_tip, 1 / kDeg, "%.4f").c_str());
  if (!r.bvp.converged) {
    std::printf("solver      did not converge (%d Newton iterations, residual %.3g rad)\n",
                r.bvp.iterations, r.bvp.residual);
    return;
  }
  std::printf("tip         %.6f, %.6f, %.6f mm\n", d.p_BTip.x() * 1e3, d.p_BTip.y() * 1e3,
              d.p_BTip.z() * 1e3);
  std::printf("S           %.6g (%s)\n", d.S, d.S > 0 ? "locally stable" : "not locally stable");
  std::printf("d_sta       %.4f deg: %s (sigma %.6g", r.stability.d_sta / kDeg,
              r.stability.stable ? "stable" : "unstable", r.stability.sigma);
  if (r.stability.critical_pair >= 0) {
    std::printf(", critical pair %d-%d", r.stability.critical_pair, r.stability.critical_pair + 1);
  }
  std::printf(")\n");
  if (req.tip_angles) {
    std::printf("solver      one tip-to-base pass (tip angles given)\n");
  } else {
    std::printf("solver      converged, %d Newton iterations, root from start %d, %s (%d found)\n",
                r.bvp.iterations, r.bvp.start_index, r.bvp.unique ? "unique" : "not unique",
                r.bvp.roots_found);
  }
}

void printJson(const kinematics::RobotModel& model, const kinematics::ConfigurationRequest& req,
               const kinematics::ConfigurationSolution& r, const kinematics::KinematicsData& d) {
  const bool ok = r.bvp.converged;
  const double nan = std::nan("");
  std::printf("{\n");
  std::printf("  \"robot\": %s,\n", jsonString(model.name()).c_str());
  std::printf("  \"mode\": \"%s\",\n", req.tip_angles ? "tip_angles" : "base_angles");
  std::printf("  \"arc_step_m\": %s,\n", jsonNumber(req.arc_step).c_str());
  std::printf("  \"s_end_m\": %s,\n", jsonArray(req.s_end).c_str());
  std::printf("  \"phi_m\": %s,\n", jsonArray(r.phi).c_str());
  std::printf("  \"tip_m\": %s,\n", ok ? jsonArray(d.p_BTip).c_str() : "null");
  std::printf("  \"alpha_base_rad\": %s,\n", jsonArray(d.alpha_base).c_str());
  std::printf("  \"alpha_tip_rad\": %s,\n", jsonArray(d.alpha_tip).c_str());
  std::printf("  \"S\": %s,\n", jsonNumber(ok ? d.S : nan).c_str());
  std::printf("  \"locally_stable\": %s,\n", ok && d.S > 0 ? "true" : "false");
  std::printf("  \"sigma\": %s,\n", jsonNumber(ok ? r.stability.sigma : nan).c_str());
  std::printf("  \"d_sta_deg\": %s,\n", jsonNumber(ok ? r.stability.d_sta / kDeg : nan).c_str());
  std::printf("  \"critical_pair\": %d,\n", r.stability.critical_pair);
  std::printf("  \"stable\": %s,\n", ok && r.stability.stable ? "true" : "false");
  std::printf("  \"converged\": %s,\n", ok ? "true" : "false");
  if (req.tip_angles) {
    std::printf("  \"unique\": null,\n  \"roots_found\": null,\n  \"root_start\": null,\n");
  } else {
    std::printf("  \"unique\": %s,\n", r.bvp.unique ? "true" : "false");
    std::printf("  \"roots_found\": %d,\n", r.bvp.roots_found);
    std::printf("  \"root_start\": %d,\n", r.bvp.start_index);
  }
  std::printf("  \"iterations\": %d,\n", r.bvp.iterations);
  std::printf("  \"residual_rad\": %s\n", jsonNumber(r.bvp.residual).c_str());
  std::printf("}\n");
}

void runFk(const FkOptions& o) {
  std::shared_ptr<const kinematics::RobotModel> model;
  try {
    model = o.robot.empty() ? config::loadDefaultRobot() : config::loadRobotFile(o.robot);
  } catch (const config::ConfigError& e) {
    throw UsageError{e.what()};
  }
  if (o.beta_mm.empty() == o.phi_mm.empty()) {
    throw UsageError{"give exactly one of --beta-mm (clamp positions) and --phi-mm (extensions)"};
  }
  if (o.alpha_deg.empty()) throw UsageError{"--alpha-deg: required (one angle per tube)"};
  const std::vector<double> step = parseList("--arc-step-mm", o.arc_step_mm);
  if (step.size() != 1 || !(step[0] >= 0.01 && step[0] <= 10)) {
    throw UsageError{"--arc-step-mm: expected one step in [0.01, 10] mm, got '" + o.arc_step_mm +
                     "'"};
  }
  kinematics::ConfigurationRequest req;
  req.arc_step = step[0] * 1e-3;
  req.tip_angles = o.tip_angles;
  if (!o.beta_mm.empty()) {
    req.s_end = model->tubeEndsFromBeta(parseVector("--beta-mm", o.beta_mm, model->numTubes(),
                                                    "one per tube, innermost first", 1e-3));
  } else {
    req.s_end = model->tubeEndsFromPhi(parseVector("--phi-mm", o.phi_mm, model->numSections(),
                                                   "one per section, innermost first", 1e-3));
  }
  req.alpha = parseVector("--alpha-deg", o.alpha_deg, model->numTubes(),
                          "one per tube, innermost first", kDeg);
  checkPlacement(*model, req.s_end);

  kinematics::KinematicsData data(*model, req.arc_step);
  const kinematics::ConfigurationSolution r = kinematics::solveConfiguration(*model, req, data);
  if (o.json) {
    printJson(*model, req, r, data);
  } else {
    printText(*model, req, r, data);
  }
  std::fflush(stdout);
  if (!r.bvp.converged) {
    std::fprintf(stderr, "error: the base-to-tip solve found no equilibrium\n");
    exitCode() = 1;
  }
}

const CommandRegistrar kRegisterFk("fk", [](CLI::App& root) {
  auto opts = std::make_shared<FkOptions>();
  CLI::App* sub = root.add_subcommand(
      "fk",
      "Forward kinematics of one configuration: tip position, base and tip angles, S = det J_TB "
      "and the paper's stability margin d_sta. Lists are comma separated, innermost tube (or "
      "section) first. Exit code 0 solved, 1 no equilibrium found, 2 bad input.");
  sub->add_option("--robot", opts->robot,
                  "robot YAML file (default: the embedded config/robots/paper-table2.yaml)");
  sub->add_option("--beta-mm", opts->beta_mm,
                  "clamp (proximal end) position of each tube relative to the base plane [mm]; "
                  "the tube ends at beta + length");
  sub->add_option("--phi-mm", opts->phi_mm,
                  "extension of each section beyond the next outer section's end [mm]");
  sub->add_option("--alpha-deg", opts->alpha_deg,
                  "base (actuator) angle of each tube [deg], or tip angles with --tip-angles");
  sub->add_flag("--tip-angles", opts->tip_angles,
                "--alpha-deg gives tip angles: one tip-to-base pass, no iteration");
  sub->add_option("--arc-step-mm", opts->arc_step_mm, "integration step eps_Arc [mm]")
      ->capture_default_str();
  sub->add_flag("--json", opts->json, "print JSON (numbers with 10 significant digits, SI units)");
  sub->callback([opts] { runFk(*opts); });
});

}  // namespace

void checkPlacement(const kinematics::RobotModel& model, const Eigen::VectorXd& s_end) {
  const std::string reason = kinematics::placementError(model, s_end);
  if (!reason.empty()) throw UsageError{"invalid tube placement: " + reason};
}

void addConfigurationFlags(CLI::App* sub, ConfigurationFlags& f) {
  sub->add_option("--beta-mm", f.beta_mm,
                  "clamp position of each tube relative to the base plane [mm]");
  sub->add_option("--phi-mm", f.phi_mm, "extension of each section [mm]");
  sub->add_option("--alpha-deg", f.alpha_deg,
                  "base angle of each tube [deg] (tip angles with --tip-angles)");
  sub->add_flag("--tip-angles", f.tip_angles,
                "--alpha-deg gives tip angles (one tip-to-base pass)");
}

void parseConfiguration(const kinematics::RobotModel& model, const ConfigurationFlags& f,
                        kinematics::ConfigurationRequest& req) {
  if (f.beta_mm.empty() == f.phi_mm.empty()) {
    throw UsageError{"give exactly one of --beta-mm (clamp positions) and --phi-mm (extensions)"};
  }
  if (f.alpha_deg.empty()) throw UsageError{"--alpha-deg: required (one angle per tube)"};
  req.tip_angles = f.tip_angles;
  req.s_end = f.beta_mm.empty()
                  ? model.tubeEndsFromPhi(parseVector("--phi-mm", f.phi_mm, model.numSections(),
                                                      "one per section, innermost first", 1e-3))
                  : model.tubeEndsFromBeta(parseVector("--beta-mm", f.beta_mm, model.numTubes(),
                                                       "one per tube, innermost first", 1e-3));
  req.alpha = parseVector("--alpha-deg", f.alpha_deg, model.numTubes(),
                          "one per tube, innermost first", kDeg);
  checkPlacement(model, req.s_end);
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string jsonArray(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out = "[";
  for (int i = 0; i < v.size(); ++i) out += (i ? ", " : "") + jsonNumber(v[i]);
  return out + "]";
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace ctr::app
