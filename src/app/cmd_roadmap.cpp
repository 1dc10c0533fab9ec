// ctrguide roadmap build | info: the roadmap builder on this machine's threads (the MPI
// builder is the separate ctrguide-mpi executable, so MPI never slows this one's start-up).
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "ctr/core/stop.h"
#include "ctr/roadmap/command.h"
#include "ctr/roadmap/info.h"
#include "ctr/roadmap/prune.h"
#include "ctr/roadmap/terminal.h"

namespace {

using namespace ctr::roadmap;

void runBuild(const BuildCliOptions& o) {
  if (o.out.empty()) throw ctr::app::UsageError{"--out: a roadmap file name is required"};
  for (double g : o.gammas) {
    if (!(g > 0 && g <= 1)) {
      throw ctr::app::UsageError{"--gamma: values must lie in (0, 1], got " + std::to_string(g)};
    }
  }
  if (o.vertices && !o.gammas.empty() && *o.vertices < o.gammas.size()) {
    throw ctr::app::UsageError{"--vertices: at least one per gamma value"};
  }
  if (o.k_e < 1 || o.k_e > 16) throw ctr::app::UsageError{"--k-e: must be in 1..16"};
  if (o.block_size < 1) throw ctr::app::UsageError{"--block-size: must be positive"};
  SceneBuildDefaults defaults;
  const SamplingProblem problem = problemForScene(o.scene, &defaults);
  BuildRequest q = makeBuildRequest(o, defaults);
  if (o.vertices && *o.vertices < q.stages.size()) {
    throw ctr::app::UsageError{"--vertices: at least one per gamma value (" +
                               std::to_string(q.stages.size()) + " in the schedule)"};
  }
  printBuildProgress(q, o.quiet);
  q.stop = ctr::core::stopOnSignals();
  const auto t0 = std::chrono::steady_clock::now();
  const BuildReport rep = buildRoadmap(problem, q);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rep.already_done) {
    std::printf("%s already holds this roadmap (use --force to rebuild)\n", o.out.c_str());
    return;
  }
  std::printf("%s", formatSummary(rep.stats).c_str());
  if (!rep.complete) {
    std::fprintf(stderr,
                 "interrupted: the work done is saved in %s; re-run the same command to resume\n",
                 journalPath(o.out).c_str());
    ctr::app::exitCode() = 130;
    return;
  }
  std::printf(
      "vertices %llu, edges %llu; sampling %.1f s, centre lines %.1f s, local planning "
      "%.1f s; this run %.1f s%s\nwrote %s\n",
      static_cast<unsigned long long>(rep.vertices), static_cast<unsigned long long>(rep.edges),
      rep.info.sampling_s, rep.info.centreline_s, rep.info.edges_s, wall,
      rep.blocks_resumed ? " (resumed)" : "", o.out.c_str());
}

const ctr::app::CommandRegistrar kRoadmap("roadmap", [](CLI::App& root) {
  CLI::App* rm =
      root.add_subcommand("roadmap", "Build or inspect a roadmap of safe configurations");
  rm->require_subcommand(1);

  auto o = std::make_shared<BuildCliOptions>();
  auto gamma_text = std::make_shared<std::string>();
  CLI::App* build = rm->add_subcommand(
      "build", "Sample safe configurations (7) and connect them (8)-(9); resumable");
  build->add_option("--scene", o->scene, "Scene YAML, 'default' or 'synthetic'")
      ->capture_default_str();
  build->add_option("--out", o->out, "Output roadmap file (.rmap)")->required();
  build->add_option("--vertices", o->vertices,
                    "Total vertices, split over the gamma values (default 209,715 each)");
  build->add_option("--gamma", *gamma_text,
                    "gamma_phi schedule, comma separated (default: the scene's roadmap.gamma_phi, "
                    "else 0.25,0.3,0.35,0.5,1.0)");
  build->add_option("--seed", o->seed, "Seed for a reproducible build");
  build->add_option("--threads", o->threads, "Threads (0: all cores)")->capture_default_str();
  build->add_option("--d-col-mm", o->d_col_mm, "d_col threshold of (7) [mm] (default: scene)");
  build->add_option("--d-sta-deg", o->d_sta_deg, "d_sta threshold of (7) [deg] (default: scene)");
  build->add_option("--k-e", o->k_e, "Edges kept per octant")->capture_default_str();
  auto edges_text = std::make_shared<std::string>();
  build->add_option("--edges", *edges_text,
                    "which octant selections become edges: mutual (both ends selected each "
                    "other) or union (either did); default: the scene's roadmap.edges, else "
                    "mutual");
  build->add_flag("--bridges,!--no-bridges", o->bridges,
                  "where no goal-stage walk joins a target to the start, explore (RRT-Connect, "
                  "then a goal-biased RRT) and keep the path as linked vertices (docs/roadmap.md, "
                  "Bridges; the default: --no-bridges builds without them)");
  build->add_option("--eps-cl-mm", o->eps_cl_mm, "h_cl threshold of (8) [mm]")
      ->capture_default_str();
  build
      ->add_option("--max-candidates", o->max_candidates,
                   "Nearest tips examined per vertex by the local planner (0: all within eps_max)")
      ->capture_default_str();
  build->add_option("--block-size", o->block_size, "Samples per work block")->capture_default_str();
  build->add_flag("--force", o->force, "Rebuild even if --out already holds this roadmap");
  build->add_flag("--quiet", o->quiet, "No progress output");
  build->callback([o, gamma_text, edges_text]() {
    if (!gamma_text->empty()) o->gammas = ctr::app::parseList("--gamma", *gamma_text);
    try {
      if (!edges_text->empty()) o->edge_rule = parseEdgeRule(*edges_text);
    } catch (const std::invalid_argument& e) {
      throw ctr::app::UsageError{std::string("--edges: ") + e.what()};
    }
    runBuild(*o);
  });

  auto prune_in = std::make_shared<std::string>();
  auto prune_out = std::make_shared<std::string>();
  CLI::App* prune = rm->add_subcommand(
      "prune", "Write the largest connected component of a roadmap as a roadmap of its own");
  prune->add_option("file", *prune_in, "Roadmap file")->required();
  prune->add_option("--out", *prune_out, "Output roadmap file")->required();
  prune->callback([prune_in, prune_out]() {
    if (*prune_in == *prune_out) throw ctr::app::UsageError{"--out: must differ from the input"};
    std::shared_ptr<const Roadmap> r;
    try {
      r = Roadmap::open(*prune_in);
    } catch (const RoadmapFileError& e) {
      throw ctr::app::UsageError{e.what()};
    }
    const ctr::roadmap::PruneStats st = ctr::roadmap::writeLargestComponent(*r, *prune_out);
    std::printf("kept %zu of %zu vertices, %llu of %llu edges: %s\n", st.vertices_out,
                st.vertices_in, static_cast<unsigned long long>(st.edges_out),
                static_cast<unsigned long long>(st.edges_in), prune_out->c_str());
  });

  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = rm->add_subcommand("info", "Describe (and fully verify) a roadmap file");
  info->add_option("file", *file, "Roadmap file")->required();
  info->add_flag("--json", *json, "JSON output");
  info->callback([file, json]() {
    try {
      auto r = Roadmap::open(*file);
      std::printf("%s", describeRoadmap(*r, *json).c_str());
    } catch (const RoadmapFileError& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      ctr::app::exitCode() = 1;
    }
  });
});

}  // namespace
