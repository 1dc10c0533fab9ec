#pragma once
// The user study of the paper (Sec. V-C, Fig. 4), with simulated operators (APP.md 3, 6): N
// operators, each with its own seeded parameters, do the whole task in both modes (the starting
// mode alternating between operators), as deterministic sessions through the session engine;
// per metric the paired Wilcoxon signed-rank test (guided against free), medians and quartiles.
// docs/study.md has the protocol and the results.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ctr/session/metrics.h"
#include "ctr/session/session.h"
#include "ctr/study/wilcoxon.h"

namespace ctr::study {

struct StudyOptions {
  int operators = 14;
  std::uint64_t seed = 1;
  std::string out_dir = "out/study";
  int jobs = 2;          ///< sessions run at once (threads)
  double seconds = 300;  ///< time limit of one session [s]
};

struct StudyRun {
  int op = 0;
  session::Mode mode = session::Mode::kFree;
  int order = 0;  ///< 0: this operator's first session, 1: second
  session::RunResult run;
  session::SessionMetrics metrics;
  std::string log;
};

struct Summary {
  double median = 0, q1 = 0, q3 = 0, min = 0, max = 0;
};

struct MetricResult {
  std::string key;    ///< e.g. "duration_s"
  std::string label;  ///< e.g. "i duration"
  std::string unit;   ///< e.g. "s"
  Summary free, guided;
  WilcoxonResult test;                             ///< guided against free
  std::vector<double> free_values, guided_values;  ///< per operator
};

struct StudyResult {
  StudyOptions options;
  std::vector<StudyRun> runs;  ///< operator-major: op 0 first and second, op 1 ...
  std::vector<MetricResult> metrics;
  double wall_s = 0;
};

/// The configuration of one simulated operator's deterministic session on `base`: the mode,
/// its operator kind (free or guided), operator `op` of `seed`, the time limit.
session::SessionConfig operatorSession(const session::SessionConfig& base, session::Mode mode,
                                       std::uint64_t seed, int op, double seconds);

/// Progress: runs done of total, wall seconds so far; return false to stop after the running
/// sessions.
using StudyProgress = std::function<bool(int done, int total, double wall_s)>;

/// Runs the study on `base` (buildSetup with a roadmap: guided mode plans). Logs are kept in
/// options.out_dir/logs. Throws session::SessionConfigError for a base without a roadmap.
StudyResult runStudy(const session::SessionSetup& base, const StudyOptions& options,
                     const StudyProgress& progress = {});

/// The statistics of runs (what runStudy fills in; public for tests).
std::vector<MetricResult> analyse(const std::vector<StudyRun>& runs, int operators);

/// Writes runs.csv, results.md and results.json into dir.
void writeResults(const StudyResult& result, const std::string& dir);

/// Box plots per metric and mode in the Fig. 4 layout (boxplots.png) through gnuplot, from a
/// generated script (boxplots.gp) and data file; returns false with why when gnuplot is
/// missing or fails (the other outputs are still written).
bool writeBoxPlots(const StudyResult& result, const std::string& dir, std::string& why);

/// Tip trajectories of operator `op` in both modes drawn in the anatomy (trajectory_free.png,
/// trajectory_guided.png) through the off-screen renderer; false with why when this build or
/// machine has none.
bool writeTrajectories(const StudyResult& result, const std::string& dir, int op, std::string& why);

}  // namespace ctr::study
