// `ctrguide plan`: one guidance query over a roadmap (SPEC 4) from the scene's start (or a given)
// configuration to a target, and with --follow the headless follow of the smoothed path by the
// IK and the rate-limited robot (session/follow.h).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/anatomy/tip_route.h"
#include "ctr/ik/scene_collision.h"
#include "ctr/planner/path_csv.h"
#include "ctr/planner/path_quality.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#include "ctr/scene/tip_route_options.h"
#include "ctr/session/follow.h"
#include "ctr/session/guidance.h"
#include "scene_roadmap.h"
#include "task_target.h"

namespace ctr::app {
namespace {

struct PlanOptions {
  std::string roadmap, scene;
  int target_index = kTargetNotGiven;  // 1-based (task_target.h)
  std::string target_mm;
  std::string from_phi_mm, from_alpha_deg;
  bool from_tip_angles = false;
  int targets_max = 8;
  double weight = planner::kGuidanceHeuristicWeight;  // the sessions'
  std::string heuristic = "landmarks";
  double target_radius_mm = 1.0;
  int threads = 0;
  bool follow = false;
  double speed_mm_s = 5.0;
  std::string csv;
  std::string follow_csv;
  bool json = false;
  bool post_process = false;  // explicit --post-process (the default; kept for scripts)
  bool raw = false;           // --raw: A*'s path as found, without the post-processing
};

/// The start: phi and tip angles (and, from them, alpha^B and the tip in world).
planner::Configuration startConfiguration(const scene::Scene& s, const PlanOptions& o) {
  const kinematics::RobotModel& model = *s.robot;
  Eigen::VectorXd phi = s.start_phi, alpha_tip = s.start_alpha_tip;
  if (o.from_phi_mm.empty() != o.from_alpha_deg.empty()) {
    throw UsageError{"--from-phi-mm and --from-alpha-deg go together"};
  }
  if (!o.from_phi_mm.empty()) {
    phi = parseVector("--from-phi-mm", o.from_phi_mm, model.numSections(),
                      "one per section, innermost first", 1e-3);
    const std::string why = model.checkPhi(phi);
    if (!why.empty()) throw UsageError{"--from-phi-mm: " + why};
    const Eigen::VectorXd alpha =
        parseVector("--from-alpha-deg", o.from_alpha_deg, model.numTubes(),
                    "one per tube, innermost first", kDeg);
    kinematics::ConfigurationRequest req;
    req.s_end = model.tubeEndsFromPhi(phi);
    req.alpha = alpha;
    req.tip_angles = o.from_tip_angles;
    req.arc_step = s.thresholds.arc_step_fk;
    req.stability = false;  // only the equilibrium's tip angles are needed here
    kinematics::KinematicsData data(model, req.arc_step);
    const kinematics::ConfigurationSolution r = kinematics::solveConfiguration(model, req, data);
    if (!r.bvp.converged) throw UsageError{"--from-alpha-deg: no equilibrium for these angles"};
    alpha_tip = data.alpha_tip;
  }
  return session::plannerConfiguration(model, s.X_WB, phi, alpha_tip, s.thresholds.arc_step_fk);
}

void runPlan(const PlanOptions& o) {
  if (o.roadmap.empty()) throw UsageError{"--roadmap: required"};
  if ((o.target_index != kTargetNotGiven) == !o.target_mm.empty()) {
    throw UsageError{"give exactly one of --target-index I and --target-mm X,Y,Z"};
  }
  if (o.targets_max < 1) throw UsageError{"--targets-max: must be >= 1"};
  if (!(o.weight >= 1.0) || !std::isfinite(o.weight)) throw UsageError{"--weight: must be >= 1"};
  if (!(o.target_radius_mm > 0 && o.target_radius_mm <= 10))
    throw UsageError{"--target-radius-mm: must lie in (0, 10]"};
  if (!o.follow_csv.empty() && !o.follow) throw UsageError{"--follow-csv: needs --follow"};
  if (!(o.speed_mm_s > 0 && o.speed_mm_s <= 100))
    throw UsageError{"--speed-mm-s: must lie in (0, 100]"};
  const scene::Scene s = loadSceneFor(o.scene, o.roadmap);
  Eigen::Vector3d p_WT;
  if (o.target_index != kTargetNotGiven) {
    p_WT = s.targets_W[taskTargetIndex("--target-index", o.target_index, s.targets_W.size())];
  } else {
    p_WT = parseVector("--target-mm", o.target_mm, 3, "x, y, z in the world frame", 1e-3);
  }
  const planner::Configuration start = startConfiguration(s, o);

  const std::shared_ptr<const roadmap::Roadmap> rm = openRoadmapFor(s, o.roadmap);
  planner::PlannerOptions po;
  po.target_radius = o.target_radius_mm * 1e-3;
  po.max_targets = o.targets_max;
  po.heuristic_weight = o.weight;
  if (o.heuristic == "tip") {
    po.heuristic = planner::Heuristic::kTipDistance;
  } else if (o.heuristic == "joint") {
    po.heuristic = planner::Heuristic::kJointLowerBound;
  } else if (o.heuristic == "landmarks") {
    po.heuristic = planner::Heuristic::kLandmarks;
  } else {
    throw UsageError{"--heuristic: expected tip, joint or landmarks, got '" + o.heuristic + "'"};
  }
  po.threads = o.threads;
  if (o.raw && o.post_process) throw UsageError{"--raw and --post-process: give one"};
  // As a session publishes it: post-processed unless --raw asks for A*'s path.
  po.post_process = !o.raw;
  std::unique_ptr<planner::Planner> pl;
  try {
    pl = std::make_unique<planner::Planner>(rm, roadmap::sceneProblem(s), s.X_WB, po);
  } catch (const planner::PlannerError& e) {
    throw UsageError{o.roadmap + ": " + e.what()};
  }
  const planner::PlanResult r = pl->plan(start, p_WT);
  const int ns = s.robot->numSections(), nt = s.robot->numTubes();
  // Path quality (issue 20): the tip's shortest free route between the path's ends and the
  // guidance curve's self-approach (samples more than 5 mm apart along it).
  double route_mm = 0, ratio = 0, self_mm = 0;
  bool have_route = false, have_self = false;
  if (r.status == planner::PlanStatus::kFound && r.samples.size() >= 2) {
    std::vector<Eigen::Vector3d> curve;
    curve.reserve(r.samples.size());
    for (const auto& p : r.samples) curve.push_back(p.p_W);
    const double sa = planner::selfApproach(curve, 5e-3);
    have_self = std::isfinite(sa);
    self_mm = sa * 1e3;
    const anatomy::TipRouter router(s.anatomy, scene::tipRouteOptions(s));
    const anatomy::TipRoute route = router.route(curve.front(), curve.back());
    if (route.status == anatomy::TipRouteStatus::kFound && route.length > 0) {
      have_route = true;
      route_mm = route.length * 1e3;
      ratio = r.path_length / route.length;
    }
  }
  auto orNull = [](bool have, double v) { return have ? jsonNumber(v) : std::string("null"); };

  if (!o.csv.empty()) {
    std::ofstream out(o.csv);
    if (!out) throw std::runtime_error(o.csv + ": cannot write");
    planner::writePathCsv(out, r.samples, ns, nt);
    if (!out.flush()) throw std::runtime_error(o.csv + ": write failed");
  }

  session::FollowResult f;
  bool followed = false;
  if (o.follow && r.status == planner::PlanStatus::kFound) {
    Eigen::VectorXd q0(ns + nt);
    q0 << start.phi, start.alpha_tip;
    const session::GuidanceRoute route =
        session::followRouteFromPlan(r, ns, q0, start.p_WTip, p_WT);
    session::FollowOptions fo;
    fo.speed = o.speed_mm_s * 1e-3;
    fo.record_trace = !o.follow_csv.empty();
    auto problem = ik::makeSceneProblem(s);
    try {
      f = session::followRoute(problem, route, q0, fo);
    } catch (const std::invalid_argument& e) {
      throw UsageError{std::string("--follow: ") + e.what()};
    }
    followed = true;
    if (!o.follow_csv.empty()) {
      std::ofstream out(o.follow_csv);
      if (!out) throw std::runtime_error(o.follow_csv + ": cannot write");
      session::writeFollowCsv(out, f, ns, 10);
      if (!out.flush()) throw std::runtime_error(o.follow_csv + ": write failed");
    }
  }

  if (o.json) {
    std::printf("{\n  \"status\": %s,\n", jsonString(planner::toString(r.status)).c_str());
    auto id = [](std::uint32_t v) {
      return v == planner::kNoVertex ? std::string("null") : std::to_string(v);
    };
    std::printf("  \"source_vertex\": %s,\n  \"target_vertex\": %s,\n  \"end_vertex\": %s,\n",
                id(r.source_vertex).c_str(), id(r.target_vertex).c_str(), id(r.end_vertex).c_str());
    std::printf("  \"source_method\": %s,\n  \"candidates\": %zu,\n",
                jsonString(planner::toString(r.source_method)).c_str(), r.candidates);
    std::printf("  \"target_mm\": %s,\n  \"start_tip_mm\": %s,\n", jsonArray(p_WT * 1e3).c_str(),
                jsonArray(start.p_WTip * 1e3).c_str());
    std::printf("  \"path_vertices\": [");
    for (std::size_t i = 0; i < r.path_vertices.size(); ++i) {
      std::printf("%s%u", i ? ", " : "", r.path_vertices[i]);
    }
    std::printf("],\n  \"path_tip_mm\": [");
    for (std::size_t i = 0; i < r.samples.size(); ++i) {
      const Eigen::Vector3d p = r.samples[i].p_W * 1e3;
      std::printf("%s[%.4f, %.4f, %.4f]", i ? ", " : "", p.x(), p.y(), p.z());
    }
    std::printf("],\n  \"path_length_mm\": %s,\n  \"cost\": %s,\n  \"query_ms\": %s",
                jsonNumber(r.path_length * 1e3).c_str(), jsonNumber(r.cost).c_str(),
                jsonNumber(r.query_time_s * 1e3).c_str());
    if (!o.raw) {
      std::printf(
          ",\n  \"improved\": %s,\n  \"raw_path_length_mm\": %s,\n  \"improve_ms\": %s,\n  "
          "\"shortcut_evaluations\": %d,\n  \"shortcuts_taken\": %d",
          r.improved ? "true" : "false", jsonNumber(r.raw_path_length * 1e3).c_str(),
          jsonNumber(r.times.improve_s * 1e3).c_str(), r.shortcut.evaluations, r.shortcut.taken);
    }
    std::printf(",\n  \"tip_route_mm\": %s,\n  \"route_ratio\": %s,\n  \"self_approach_mm\": %s",
                orNull(have_route, route_mm).c_str(), orNull(have_route, ratio).c_str(),
                orNull(have_self, self_mm).c_str());
    if (o.follow) {
      std::printf(",\n  \"follow_status\": %s", jsonString(!followed   ? "not_run"
                                                           : f.reached ? "reached"
                                                                       : "not_reached")
                                                    .c_str());
      if (followed) {
        std::printf(
            ",\n  \"final_error_mm\": %s,\n  \"min_d_col_mm\": %s,\n  \"min_d_sta_deg\": "
            "%s,\n  \"follow_s\": %s,\n  \"safe_every_tick\": %s,\n  \"held_ticks\": %ld",
            jsonNumber(f.final_error * 1e3).c_str(), jsonNumber(f.min_d_col * 1e3).c_str(),
            jsonNumber(f.min_d_sta / kDeg).c_str(), jsonNumber(f.follow_s).c_str(),
            f.safe_every_tick ? "true" : "false", f.held_ticks);
      }
    }
    std::printf("\n}\n");
  } else {
    std::printf("status        %s\n", planner::toString(r.status));
    std::printf("start tip     %.2f, %.2f, %.2f mm (world)\n", start.p_WTip.x() * 1e3,
                start.p_WTip.y() * 1e3, start.p_WTip.z() * 1e3);
    std::printf("target        %.2f, %.2f, %.2f mm (%zu vertices within %.2g mm)\n", p_WT.x() * 1e3,
                p_WT.y() * 1e3, p_WT.z() * 1e3, r.candidates, o.target_radius_mm);
    if (r.status == planner::PlanStatus::kFound) {
      std::printf("source        vertex %u (%s)\n", r.source_vertex,
                  planner::toString(r.source_method));
      std::printf("path          %zu vertices, %.2f mm smoothed (%zu samples), cost %.4f\n",
                  r.path_vertices.size(), r.path_length * 1e3, r.samples.size(), r.cost);
      if (have_route) {
        std::printf("tip route     %.2f mm (shortest free route; path / route %.3f)\n", route_mm,
                    ratio);
      }
      if (have_self) std::printf("self-approach %.2f mm (samples > 5 mm apart)\n", self_mm);
    }
    std::printf("query         %.3f ms\n", r.query_time_s * 1e3);
    if (followed) {
      std::printf(
          "follow        %s: error %.4f mm after %.2f s (simulated); min d_col %.3f mm, "
          "min d_sta %.2f deg, %ld ticks held\n",
          f.reached ? "reached" : "NOT reached", f.final_error * 1e3, f.follow_s, f.min_d_col * 1e3,
          f.min_d_sta / kDeg, f.held_ticks);
    }
  }
  std::fflush(stdout);
  exitCode() = r.status == planner::PlanStatus::kFound && (!o.follow || f.reached) ? 0 : 1;
}

const CommandRegistrar kRegisterPlan("plan", [](CLI::App& root) {
  auto opts = std::make_shared<PlanOptions>();
  CLI::App* sub = root.add_subcommand(
      "plan",
      "Guidance path over a roadmap (SPEC 4) from the scene's start configuration (or --from-*) "
      "to a target; --follow runs the IK and the robot along it headless. Exit 0 found (and "
      "reached), 1 not, 2 bad input.");
  sub->add_option("--roadmap", opts->roadmap, "roadmap file built for the scene")->required();
  sub->add_option("--scene", opts->scene, "scene YAML file (default: the embedded default)");
  sub->add_option("--target-index", opts->target_index, "the scene's target I (1-based)");
  sub->add_option("--target-mm", opts->target_mm, "target x,y,z in the world frame [mm]");
  sub->add_option("--from-phi-mm", opts->from_phi_mm, "start: extension per section [mm]");
  sub->add_option("--from-alpha-deg", opts->from_alpha_deg,
                  "start: base angle per tube [deg] (tip angles with --from-tip-angles)");
  sub->add_flag("--from-tip-angles", opts->from_tip_angles, "--from-alpha-deg gives tip angles");
  sub->add_option("--targets-max", opts->targets_max, "N_s^max of (10) (default 8)");
  sub->add_option("--weight", opts->weight,
                  "A* heuristic weight w >= 1 (default 1.5, the sessions'; 1: optimal A*)");
  sub->add_option("--heuristic", opts->heuristic,
                  "A* heuristic: tip (SPEC 4's tip distance), joint (joint-space lower bound of "
                  "(9)) or landmarks (ALT, default; docs/planner.md)");
  sub->add_option("--target-radius-mm", opts->target_radius_mm, "d^T,thres [mm] (default 1)");
  sub->add_option("--threads", opts->threads, "search threads (0: all cores)");
  sub->add_flag("--follow", opts->follow,
                "follow the path headless (IK + rate-limited robot, simulated clock)");
  sub->add_option("--speed-mm-s", opts->speed_mm_s, "set-point speed with --follow (default 5)");
  sub->add_flag("--post-process", opts->post_process,
                "the default, as sessions publish it: shortcut the A* path in joint space, every "
                "configuration checked by (7), then smooth it (issue 20; docs/planner.md)");
  sub->add_flag("--raw", opts->raw, "A*'s path as found, without the post-processing");
  sub->add_option("--csv", opts->csv, "write the path's samples with their joint values");
  sub->add_option("--follow-csv", opts->follow_csv,
                  "with --follow: write the follow's trace (every 10 ms: set-point, tip, d_col, "
                  "d_sta, the robot's joints)");
  sub->add_flag("--json", opts->json,
                "print JSON: status, source_vertex, target_vertex, path_vertices, path_tip_mm, "
                "path_length_mm, cost, query_ms, improved, raw_path_length_mm (not with --raw), "
                "tip_route_mm, route_ratio, self_approach_mm (null when undefined) (+ "
                "follow_status, final_error_mm, ...)");
  sub->callback([opts] { runPlan(*opts); });
});

}  // namespace
}  // namespace ctr::app
