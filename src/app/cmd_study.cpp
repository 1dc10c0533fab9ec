// ctrguide study: the paper's user study (Sec. V-C, Fig. 4) with simulated operators, through
// the session engine: per operator both modes, the Wilcoxon test per metric, tables and plots.
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/study/study.h"
#include "progress.h"

namespace ctr::app {
namespace {

struct StudyCli {
  std::string scene, roadmap, out = "out/study";
  int operators = 14, jobs = 2;
  std::uint64_t seed = 1;
  double seconds = 300;
  bool json = false, quiet = false;
};

void runStudyCommand(const StudyCli& c) {
  if (c.roadmap.empty()) {
    throw UsageError{
        "--roadmap: required (guided mode plans on it; build one with `ctrguide "
        "roadmap build`)"};
  }
  if (c.operators < 2 || c.operators > 200) throw UsageError{"--operators: 2 to 200"};
  if (c.jobs < 1 || c.jobs > 64) throw UsageError{"--jobs: 1 to 64"};
  if (!(c.seconds > 0 && c.seconds <= 3600)) throw UsageError{"--seconds: (0, 3600]"};
  session::SessionConfig cfg;
  cfg.scene_path = c.scene;
  cfg.roadmap_path = c.roadmap;
  cfg.mode = session::Mode::kGuided;
  const session::SessionSetup base = session::buildSetup(cfg);
  study::StudyOptions o;
  o.operators = c.operators;
  o.seed = c.seed;
  o.out_dir = c.out;
  o.jobs = c.jobs;
  o.seconds = c.seconds;
  ProgressLine progress("study (sessions)", !c.quiet && !c.json);
  const study::StudyResult r = study::runStudy(base, o, [&](int done, int total, double) {
    progress.update(done, total);
    return true;
  });
  progress.finish();
  study::writeResults(r, c.out);
  std::string why;
  const bool plots = study::writeBoxPlots(r, c.out, why);
  if (!plots) std::fprintf(stderr, "warning: %s\n", why.c_str());
  std::string why_traj;
  const bool traj = study::writeTrajectories(r, c.out, 0, why_traj);
  if (!traj) std::fprintf(stderr, "warning: no trajectory pictures: %s\n", why_traj.c_str());
  if (c.json) {
    std::printf(
        "{\n  \"operators\": %d,\n  \"seed\": %llu,\n  \"out\": %s,\n  \"wall_s\": %.1f,\n"
        "  \"plots\": %s,\n  \"trajectories\": %s,\n  \"metrics\": {",
        c.operators, static_cast<unsigned long long>(c.seed), jsonString(c.out).c_str(), r.wall_s,
        plots ? "true" : "false", traj ? "true" : "false");
    for (std::size_t i = 0; i < r.metrics.size(); ++i) {
      const study::MetricResult& m = r.metrics[i];
      std::printf(
          "%s\n    %s: {\"free\": {\"median\": %s, \"q1\": %s, \"q3\": %s}, "
          "\"guided\": {\"median\": %s, \"q1\": %s, \"q3\": %s}, \"p\": %s, "
          "\"effect\": %s}",
          i ? "," : "", jsonString(m.key).c_str(), jsonNumber(m.free.median).c_str(),
          jsonNumber(m.free.q1).c_str(), jsonNumber(m.free.q3).c_str(),
          jsonNumber(m.guided.median).c_str(), jsonNumber(m.guided.q1).c_str(),
          jsonNumber(m.guided.q3).c_str(), jsonNumber(m.test.p).c_str(),
          jsonNumber(m.test.rank_biserial).c_str());
    }
    std::printf("\n  }\n}\n");
    return;
  }
  std::printf(
      "%d operators, %zu sessions in %.0f s; results in %s (results.md, results.json, "
      "runs.csv%s%s)\n",
      c.operators, r.runs.size(), r.wall_s, c.out.c_str(), plots ? ", boxplots.png" : "",
      traj ? ", trajectory_free.png, trajectory_guided.png" : "");
  std::printf("%-22s %-8s %-24s %-24s %-10s\n", "metric", "unit", "free median [q1, q3]",
              "guided median [q1, q3]", "p");
  for (const study::MetricResult& m : r.metrics) {
    std::printf("%-22s %-8s %7.4g [%7.4g, %7.4g] %7.4g [%7.4g, %7.4g] %.4g\n", m.label.c_str(),
                m.unit.c_str(), m.free.median, m.free.q1, m.free.q3, m.guided.median, m.guided.q1,
                m.guided.q3, m.test.p);
  }
}

const CommandRegistrar kRegisterStudy("study", [](CLI::App& root) {
  auto c = std::make_shared<StudyCli>();
  CLI::App* sub = root.add_subcommand(
      "study",
      "The paper's user study with simulated operators: both modes per operator, the "
      "Wilcoxon signed-rank test per metric, tables and box plots");
  sub->add_option("--scene", c->scene, "scene file (default: the embedded default scene)");
  sub->add_option("--roadmap", c->roadmap, "roadmap of the scene (required)");
  sub->add_option("--operators", c->operators, "simulated operators")->capture_default_str();
  sub->add_option("--seed", c->seed, "seed of the operators' parameters")->capture_default_str();
  sub->add_option("--out", c->out, "output folder")->capture_default_str();
  sub->add_option("--jobs", c->jobs, "sessions at once")->capture_default_str();
  sub->add_option("--seconds", c->seconds, "time limit of one session [s]")->capture_default_str();
  sub->add_flag("--json", c->json, "print the results as JSON");
  sub->add_flag("--quiet", c->quiet, "no progress line");
  sub->callback([c] { runStudyCommand(*c); });
});

}  // namespace
}  // namespace ctr::app
