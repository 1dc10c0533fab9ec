// `ctrguide scene check`: is a scene a task the robot can do (APP.md 1)? Per target the nearest
// roadmap vertex tip and the vertices within d^T,thres, whether consecutive targets are joined
// by roadmap paths, and the acceptance (7) of uniform samples and per gamma_phi; for each target
// not covered, why (the nearest tip over reach, d_col, d_sta and both, and the verdict).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/core/seeds.h"
#include "ctr/core/units.h"
#include "ctr/roadmap/command.h"
#include "ctr/roadmap/feasibility.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/scene/scene.h"
#include "ctr/session/session.h"
#include "ctr/study/legs.h"
#include "scene_roadmap.h"

namespace ctr::app {
namespace {

// The task's start a suggestion goes with, as YAML: the most retracted vertex of the largest
// component.
void printSuggestedStart(const roadmap::Roadmap& rm) {
  const std::int64_t v = roadmap::suggestStartVertex(rm);
  if (v < 0) return;
  const auto i = static_cast<std::size_t>(v);
  std::printf("start:  # vertex %lld: the most retracted of the largest component\n",
              static_cast<long long>(v));
  std::printf("  phi_mm: [");
  for (int k = 0; k < rm.dims().num_sections; ++k)
    std::printf("%s%.6f", k ? ", " : "", rm.phi(i)[k] * 1e3);
  std::printf("]\n  alpha_tip_deg: [");
  for (int k = 0; k < rm.dims().num_tubes; ++k)
    std::printf("%s%.6f", k ? ", " : "", core::radToDeg(rm.alphaTip(i)[k]));
  std::printf("]\n");
}

struct SceneCheckOptions {
  std::string scene, roadmap;
  std::uint64_t samples = 20000;
  std::uint64_t seed = core::kDefaultSeed;
  int threads = 0;
  double target_radius_mm = 1.0;
  std::size_t min_candidates = 1;
  int suggest_targets = 0;
  int suggest_route = 0;
  double floor_max_mm = 7.0;
  std::vector<double> gammas;               ///< empty: FeasibilityOptions' (the roadmap schedule)
  std::uint64_t diagnose_samples = 200000;  ///< 0: no diagnosis of uncovered targets
  bool json = false;
  bool legs = false;  ///< the task's legs (study/legs.h)
  double leg_seconds = 60;
  int op = 0, jobs = 2;
  std::uint64_t operator_seed = 1;
};

// The legs of the task (--legs): straight segments and one leg session per mode.
std::vector<study::LegResult> taskLegs(const SceneCheckOptions& o) {
  session::SessionConfig cfg;
  cfg.scene_path = o.scene;
  cfg.roadmap_path = o.roadmap;
  cfg.mode = session::Mode::kGuided;
  study::LegOptions lo;
  lo.seconds = o.leg_seconds;
  lo.seed = o.operator_seed;
  lo.op = o.op;
  lo.jobs = o.jobs;
  try {
    const session::SessionSetup base = session::buildSetup(cfg);
    return study::analyseLegs(base, lo);
  } catch (const session::SessionConfigError& e) {
    throw UsageError{e.what()};
  }
}

std::string legsJson(const std::vector<study::LegResult>& legs) {
  std::string j = "[";
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const auto& l = legs[i];
    j += std::string(i ? "," : "") + "\n    {\"index\": " + std::to_string(l.index) +
         ", \"from\": " + std::to_string(l.from) +
         ", \"straight_mm\": " + jsonNumber(l.straight_m * 1e3) +
         ", \"outside_fraction\": " + jsonNumber(l.outside_fraction) +
         ", \"start_offset_mm\": " + jsonNumber(l.start_offset_m * 1e3) +
         ", \"free_reached\": " + (l.free_reached ? "true" : "false") +
         ", \"free_s\": " + jsonNumber(l.free_s) +
         ", \"guided_reached\": " + (l.guided_reached ? "true" : "false") +
         ", \"guided_s\": " + jsonNumber(l.guided_s) +
         ", \"path_mm\": " + (l.path_m >= 0 ? jsonNumber(l.path_m * 1e3) : "null") + "}";
  }
  return j + "\n  ]";
}

// A distance of the diagnosis [mm] ("none" when no configuration met the set's constraints).
std::string diagMm(const roadmap::NearestConfiguration& c) {
  if (!c.found) return "none found";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f mm", c.distance * 1e3);
  return buf;
}

// The "diagnosis" object of a target in --json.
std::string diagnosisJson(const roadmap::TargetDiagnosis& d) {
  if (!d.diagnosed) return "null";
  const auto& s = d.safe;
  const double deg = core::kRadToDeg;
  std::string j = "{\"nearest_reach_mm\": " + jsonNumber(d.reach.distance * 1e3);
  j += ", \"nearest_d_col_mm\": " + jsonNumber(d.d_col.distance * 1e3);
  j += ", \"nearest_d_sta_mm\": " + jsonNumber(d.d_sta.distance * 1e3);
  j += ", \"nearest_safe_mm\": " + jsonNumber(s.distance * 1e3);
  j += ", \"safe_d_col_mm\": " + (s.found ? jsonNumber(s.d_col * 1e3) : std::string("null"));
  j += ", \"safe_d_sta_deg\": " + (s.found ? jsonNumber(s.d_sta * deg) : std::string("null"));
  j += ", \"safe_phi_mm\": " + (s.found ? jsonArray(s.phi * 1e3) : std::string("null"));
  j +=
      ", \"safe_alpha_tip_deg\": " + (s.found ? jsonArray(s.alpha_tip * deg) : std::string("null"));
  j += ", \"safe_tip_mm\": " + (s.found ? jsonArray(s.p_WTip * 1e3) : std::string("null"));
  j += ", \"verdict\": " + jsonString(roadmap::verdictText(d.verdict));
  j += ", \"evaluations\": " + std::to_string(d.evaluations) + "}";
  return j;
}

void runSceneCheck(const SceneCheckOptions& o) {
  if (!(o.target_radius_mm > 0 && o.target_radius_mm <= 10)) {
    throw UsageError{"--target-radius-mm: must lie in (0, 10]"};
  }
  if (o.threads < 0) throw UsageError{"--threads: must be >= 0"};
  if (o.diagnose_samples > roadmap::kMaxDiagnoseSamples) {
    throw UsageError{"--diagnose-samples: must lie in [0, " +
                     std::to_string(roadmap::kMaxDiagnoseSamples) + "] (0: no diagnosis)"};
  }
  for (double g : o.gammas) {
    if (!(g > 0 && g <= 10)) throw UsageError{"--gamma: every gamma_phi must lie in (0, 10]"};
  }
  if (o.legs && o.roadmap.empty()) throw UsageError{"--legs: needs --roadmap FILE"};
  if (o.legs && !(o.leg_seconds > 0 && o.leg_seconds <= 3600)) {
    throw UsageError{"--leg-seconds: must lie in (0, 3600]"};
  }
  if (o.suggest_targets > 0 && o.suggest_route > 0) {
    throw UsageError{"--suggest-targets and --suggest-route: give one"};
  }
  if (o.suggest_route > 0 && o.roadmap.empty()) {
    throw UsageError{"--suggest-route: needs --roadmap FILE"};
  }
  if (o.suggest_targets > 0 && o.roadmap.empty()) {
    throw UsageError{"--suggest-targets: needs --roadmap FILE"};
  }
  const scene::Scene s = loadSceneFor(o.scene, o.roadmap);
  std::shared_ptr<const roadmap::Roadmap> rm;
  if (!o.roadmap.empty()) rm = openRoadmapFor(s, o.roadmap);
  roadmap::FeasibilityOptions fo;
  fo.samples = o.samples;
  fo.seed = o.seed;
  fo.threads = o.threads;
  fo.target_radius = o.target_radius_mm * 1e-3;
  fo.min_candidates = o.min_candidates;
  fo.diagnose_samples = o.diagnose_samples;
  // Acceptance at the gamma_phi values a build of this scene would use, unless told otherwise.
  if (!o.gammas.empty()) {
    fo.gammas = o.gammas;
  } else {
    fo.gammas = !s.roadmap_gammas.empty() ? s.roadmap_gammas : roadmap::defaultGammas();
    fo.gammas.erase(std::remove(fo.gammas.begin(), fo.gammas.end(), 1.0), fo.gammas.end());
  }
  if (o.suggest_route > 0) {
    roadmap::RouteSuggestionOptions so;
    so.count = o.suggest_route;
    so.radius = fo.target_radius;
    so.min_candidates = std::max<std::size_t>(o.min_candidates, 1);
    const auto targets = roadmap::suggestRouteTargets(s, *rm, so);
    std::printf(
        "# %zu targets on a route covered by %s (%d wanted; legs %.0f-%.0f mm, route %.0f-%.0f mm, "
        "%.0f-%.0f mm from the wall, crossing x = %.0f mm; paste into the scene file)\n",
        targets.size(), o.roadmap.c_str(), o.suggest_route, so.min_leg * 1e3, so.max_leg * 1e3,
        so.min_route * 1e3, so.max_route * 1e3, so.wall_min * 1e3, so.wall_max * 1e3,
        so.midline_x * 1e3);
    std::printf("targets_mm:\n");
    double route = 0;
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const Eigen::Vector3d& t = targets[k];
      const double leg = k ? (t - targets[k - 1]).norm() : 0.0;
      route += leg;
      std::printf("  - [%.2f, %.2f, %.2f]  # leg %.1f mm, wall %.1f mm\n", t.x() * 1e3, t.y() * 1e3,
                  t.z() * 1e3, leg * 1e3, s.anatomy->signedDistance(t) * 1e3);
    }
    std::printf("# route %.1f mm\n", route * 1e3);
    printSuggestedStart(*rm);
    std::fflush(stdout);
    exitCode() = static_cast<int>(targets.size()) == o.suggest_route ? 0 : 1;
    return;
  }
  if (o.suggest_targets > 0) {
    if (!rm) throw UsageError{"--suggest-targets: needs --roadmap FILE"};
    roadmap::TargetSuggestionOptions so;
    so.count = o.suggest_targets;
    so.radius = fo.target_radius;
    so.min_candidates = o.min_candidates;
    so.floor_max = o.floor_max_mm * 1e-3;
    const auto targets = roadmap::suggestFloorTargets(s, *rm, so);
    std::printf("# %zu targets along the floor covered by %s (paste into the scene file)\n",
                targets.size(), o.roadmap.c_str());
    std::printf("targets_mm:\n");
    for (const auto& t : targets) {
      std::printf("  - [%.2f, %.2f, %.2f]\n", t.x() * 1e3, t.y() * 1e3, t.z() * 1e3);
    }
    printSuggestedStart(*rm);
    std::fflush(stdout);
    exitCode() = static_cast<int>(targets.size()) == o.suggest_targets ? 0 : 1;
    return;
  }
  const roadmap::FeasibilityReport r = roadmap::checkFeasibility(s, rm.get(), fo);
  const std::vector<study::LegResult> legs = o.legs ? taskLegs(o) : std::vector<study::LegResult>{};
  const double uniform = r.acceptance.empty() ? -1 : r.acceptance.front().rate();
  if (o.json) {
    std::printf("{\n  \"scene\": %s,\n  \"source\": %s,\n", jsonString(s.name).c_str(),
                jsonString(s.source).c_str());
    std::printf("  \"roadmap\": %s,\n  \"target_radius_mm\": %s,\n",
                rm ? jsonString(o.roadmap).c_str() : "null",
                jsonNumber(o.target_radius_mm).c_str());
    std::printf("  \"targets\": [");
    for (std::size_t k = 0; k < r.targets.size(); ++k) {
      const auto& t = r.targets[k];
      std::printf(
          "%s\n    {\"index\": %d, \"target_mm\": %s, \"distance_from_base_mm\": %s, "
          "\"nearest_mm\": %s, \"nearest_vertex\": %lld, \"candidates\": %zu, "
          "\"diagnosis\": %s}",
          k ? "," : "", t.index, jsonArray(t.p_WT * 1e3).c_str(),
          jsonNumber(t.distance_from_base * 1e3).c_str(),
          rm ? jsonNumber(t.nearest * 1e3).c_str() : "null",
          static_cast<long long>(t.nearest_vertex), t.candidates,
          diagnosisJson(t.diagnosis).c_str());
    }
    std::printf("\n  ],\n  \"samples\": %llu,\n  \"uniform_acceptance\": %s,\n",
                static_cast<unsigned long long>(o.samples),
                uniform >= 0 ? jsonNumber(uniform).c_str() : "null");
    std::printf("  \"acceptance_per_gamma\": [");
    for (std::size_t i = 1; i < r.acceptance.size(); ++i) {
      std::printf("%s{\"gamma_phi\": %s, \"acceptance\": %s}", i > 1 ? ", " : "",
                  jsonNumber(r.acceptance[i].gamma).c_str(),
                  jsonNumber(r.acceptance[i].rate()).c_str());
    }
    std::printf("],\n  \"every_target_covered\": %s,\n  \"visitable_in_order\": %s,\n",
                r.every_target_covered ? "true" : "false", r.visitable_in_order ? "true" : "false");
    std::printf("  \"problems\": [");
    for (std::size_t i = 0; i < r.problems.size(); ++i) {
      std::printf("%s%s", i ? ", " : "", jsonString(r.problems[i]).c_str());
    }
    std::printf("],\n");
    if (o.legs) std::printf("  \"legs\": %s,\n", legsJson(legs).c_str());
    std::printf("  \"feasible\": %s\n}\n", r.feasible ? "true" : "false");
  } else {
    std::printf("scene     %s (%s)\n", s.name.c_str(), s.source.c_str());
    std::printf("roadmap   %s\n", rm ? o.roadmap.c_str() : "(none: give --roadmap FILE)");
    std::printf("target  world [mm]                    from base  nearest  within %.2g mm\n",
                o.target_radius_mm);
    for (const auto& t : r.targets) {
      std::printf("%6d  %7.2f %7.2f %7.2f   %8.2f mm ", t.index + 1, t.p_WT.x() * 1e3,
                  t.p_WT.y() * 1e3, t.p_WT.z() * 1e3, t.distance_from_base * 1e3);
      if (rm) {
        std::printf("%6.2f mm  %8zu\n", t.nearest * 1e3, t.candidates);
      } else {
        std::printf("       -         -\n");
      }
    }
    for (const auto& t : r.targets) {
      const auto& d = t.diagnosis;
      if (!d.diagnosed) continue;
      std::printf(
          "target %d: not covered (%zu vertices within %.3g mm): nearest tip reachable %s, "
          "with d_col %s, with d_sta %s, safe %s",
          t.index + 1, t.candidates, o.target_radius_mm, diagMm(d.reach).c_str(),
          diagMm(d.d_col).c_str(), diagMm(d.d_sta).c_str(), diagMm(d.safe).c_str());
      if (d.safe.found) {
        std::printf(" (d_col %.2f mm, d_sta %.2f deg)", d.safe.d_col * 1e3,
                    core::radToDeg(d.safe.d_sta));
      }
      std::printf(" -> %s\n", roadmap::verdictText(d.verdict));
    }
    for (const auto& a : r.acceptance) {
      std::printf("acceptance %s %-5.2f %8.3f %%  (%llu of %llu samples)\n",
                  a.gamma == 1.0 ? "uniform  " : "gamma_phi", a.gamma, 100.0 * a.rate(),
                  static_cast<unsigned long long>(a.accepted),
                  static_cast<unsigned long long>(a.samples));
    }
    if (o.legs) {
      std::printf("leg  from  straight  outside  free (%.0f s limit)   guided            path\n",
                  o.leg_seconds);
      for (const auto& l : legs) {
        std::printf("%3d  %4s  %5.1f mm  %5.1f %%  %-7s %6.1f s   %-7s %6.1f s  ", l.index,
                    l.from ? std::to_string(l.from).c_str() : "start", l.straight_m * 1e3,
                    100 * l.outside_fraction, l.free_reached ? "reached" : "missed", l.free_s,
                    l.guided_reached ? "reached" : "missed", l.guided_s);
        if (l.path_m >= 0) {
          std::printf("%6.1f mm\n", l.path_m * 1e3);
        } else {
          std::printf("  none\n");
        }
      }
    }
    for (const auto& p : r.problems) std::printf("problem   %s\n", p.c_str());
    std::printf("verdict   %s\n", r.feasible ? "feasible" : "NOT feasible");
  }
  std::fflush(stdout);
  exitCode() = r.feasible ? 0 : 1;
}

const CommandRegistrar kRegisterScene("scene", [](CLI::App& root) {
  CLI::App* scene = root.add_subcommand("scene", "Scene tools (see `scene check`)");
  scene->require_subcommand(1);
  auto opts = std::make_shared<SceneCheckOptions>();
  CLI::App* sub = scene->add_subcommand(
      "check",
      "Is the scene a task (APP.md 1)? Per target: nearest roadmap vertex tip and vertices "
      "within d^T,thres; targets joined in order by roadmap paths; acceptance (7) of uniform "
      "samples and per gamma_phi. Exit 0 feasible, 1 not (or no roadmap given), 2 bad input.");
  sub->add_option("--scene", opts->scene, "scene YAML file (default: the embedded default)");
  sub->add_option("--roadmap", opts->roadmap, "roadmap file built for this scene");
  sub->add_option("--samples", opts->samples,
                  "samples per acceptance estimate (uniform and each gamma_phi; 0: none)")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{100000000}));
  sub->add_option("--seed", opts->seed, "sampling seed (default 1)");
  sub->add_option("--gamma", opts->gammas,
                  "gamma_phi values to estimate acceptance at, comma-separated (default: the "
                  "schedule a roadmap build of the scene uses; Table IV's: 0.1,0.4,0.7)")
      ->delimiter(',');
  sub->add_option("--threads", opts->threads, "sampling threads (0: all cores)");
  sub->add_option("--diagnose-samples", opts->diagnose_samples,
                  "samples of the diagnosis of each uncovered target: the nearest tip over reach, "
                  "d_col, d_sta and both, and which stops it (default 200000; 0: off; at most " +
                      std::to_string(roadmap::kMaxDiagnoseSamples) + ")")
      ->check(CLI::Range(std::uint64_t{0}, roadmap::kMaxDiagnoseSamples));
  sub->add_option("--target-radius-mm", opts->target_radius_mm, "d^T,thres [mm] (default 1)");
  sub->add_option("--min-candidates", opts->min_candidates,
                  "vertices within the radius a target needs (default 1)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  sub->add_option("--suggest-targets", opts->suggest_targets,
                  "print N targets along the cavity floor that the roadmap covers (YAML) instead "
                  "of checking; how the default scene's targets were chosen")
      ->check(CLI::Range(1, 100));
  sub->add_option("--suggest-route", opts->suggest_route,
                  "print N targets on a route like the authors' task that the roadmap covers "
                  "(YAML): legs 10-18 mm, route 140-180 mm, 1-7 mm from the wall, the first half "
                  "on the base's side of x = 0 and the last half across it; how the default "
                  "scene's targets were chosen (with --min-candidates)")
      ->check(CLI::Range(1, 100));
  sub->add_option("--floor-max-mm", opts->floor_max_mm,
                  "--suggest-targets: tips at most this far above the cavity floor (default 7)")
      ->check(CLI::Range(0.5, 50.0));
  sub->add_flag("--json", opts->json,
                "print JSON: scene, targets (index, target_mm, nearest_mm, candidates, "
                "diagnosis), uniform_acceptance, legs (with --legs), feasible");
  sub->add_flag("--legs", opts->legs,
                "the task's legs (start -> target 1, target i -> i+1): straight_mm, "
                "outside_fraction, and one deterministic leg session per mode from the previous "
                "target's configuration: free_reached, free_s, guided_s, path_mm (needs "
                "--roadmap; JSON key legs)");
  sub->add_option("--leg-seconds", opts->leg_seconds, "--legs: time limit of a leg session [s]")
      ->capture_default_str();
  sub->add_option("--operator", opts->op, "--legs: the simulated operator's index")
      ->check(CLI::Range(0, 199))
      ->capture_default_str();
  sub->add_option("--operator-seed", opts->operator_seed,
                  "--legs: seed of the operators' parameters (the study's --seed)")
      ->capture_default_str();
  sub->add_option("--jobs", opts->jobs, "--legs: leg sessions at once")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub->callback([opts] { runSceneCheck(*opts); });
});

}  // namespace
}  // namespace ctr::app
