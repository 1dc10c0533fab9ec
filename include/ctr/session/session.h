#pragma once
// A whole session from its configuration (APP.md 2-4): the models built from the scene, the
// roadmap and the haptics file; the session log's header that records them; a deterministic
// run by a simulated operator (or none); and the headless replay of a log. What `ctrguide
// session --deterministic`, `ctrguide replay` and the study call.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ctr/haptics/config.h"
#include "ctr/scene/scene.h"
#include "ctr/session/engine.h"
#include "ctr/session/operator.h"
#include "ctr/session/session_log.h"

namespace ctr::roadmap {
class Roadmap;
}

namespace ctr::session {

/// A configuration that cannot be used (bad file, a roadmap of another scene, a log whose
/// header lacks what replay needs). `ctrguide` exits 2 for it.
class SessionConfigError : public std::runtime_error, public core::BadInput {
 public:
  using std::runtime_error::runtime_error;
};

/// What a session is made of: everything its log's header records.
struct SessionConfig {
  std::string scene_path;    ///< empty: the embedded default scene
  std::string roadmap_path;  ///< empty: no roadmap (free mode only: plans are refused)
  std::string haptics_path;  ///< empty: the embedded default haptics file
  Mode mode = Mode::kFree;
  OperatorKind op = OperatorKind::kNone;
  std::uint64_t seed = 1;  ///< the operator's: drawOperator(seed, operator_index)
  int operator_index = 0;
  double seconds = 600;  ///< session time limit [s]
  bool deterministic = true;
  std::string device = "sim";  ///< sim | port:<dev> | keyboard (recorded)
};

/// The built models (shared read-only) and the texts the header keeps.
struct SessionSetup {
  SessionConfig config;
  scene::Scene scene;
  std::string scene_text, scene_base_dir;
  haptics::HapticsConfig haptics;
  std::string haptics_text;
  std::shared_ptr<const roadmap::Roadmap> roadmap;
  EngineModels models;
  Eigen::VectorXd q_start;
  OperatorParams op_params;
  SessionOptions options;
};

/// Loads the scene, the haptics file and the roadmap (checked against the scene's hashes) and
/// builds the planner (one thread: deterministic) and the models. Throws SessionConfigError.
SessionSetup buildSetup(const SessionConfig& config);
/// The same with a scene already loaded (the study builds it once).
SessionSetup buildSetup(const SessionConfig& config, const SessionSetup& shared_models);

/// Program version and build id (CMake, git) as the header records them.
std::string programVersion();
std::string buildId();

/// The session log's header text (no wall-clock value when deterministic).
std::string sessionHeader(const SessionSetup& setup);
/// The configuration a log's header records; roadmap_override replaces its roadmap path.
SessionConfig configFromLog(const SessionLog& log, const std::string& roadmap_override = {});

/// The scene a log's header records: the embedded default, or the header's copy of the scene
/// text (so a replay or a picture shows what the session ran on even when the file has changed
/// since). hash_matches: the log's scene hash is the one this program builds (false: another
/// version of the scene or the anatomy generator). Throws SessionConfigError.
struct LogScene {
  scene::Scene scene;
  std::string text, base_dir;
  bool hash_matches = true;
};
LogScene sceneFromLog(const SessionLog& log);

/// Progress: (session seconds done, session seconds planned); return false to stop.
using Progress = std::function<bool(double done_s, double total_s)>;

struct RunResult {
  int targets = 0, targets_reached = 0, targets_given_up = 0, faults = 0;
  double duration_s = 0;     ///< session time until the task ended (or the limit)
  double first_path_m = -1;  ///< tip length of the first guidance path published; -1: none
  long ticks = 0;
  bool completed = false;  ///< every target reached
  bool stopped = false;    ///< the progress callback stopped it
  std::string log;
};

/// A deterministic session: the simulated hand in process (haptics::HandModel) driven by the
/// configured operator, the engine on a simulated clock, the log written as it goes.
RunResult runDeterministic(SessionSetup& setup, const std::string& log_path,
                           const Progress& progress = {});

struct ReplayResult {
  RunResult run;
  bool identical = true;           ///< every record and event equal to the original
  long first_diverging_tick = -1;  ///< -1: none
  std::vector<std::pair<std::string, double>> divergence;  ///< per output: max |difference|
};

/// Re-runs the engine on a log's recorded inputs (device states, actions other than those the
/// engine derives from buttons) and compares. The models come from the log's header;
/// roadmap_override (non-empty) replaces the roadmap path it records. out_path may be empty (no
/// new log).
ReplayResult replayLog(const SessionLog& log, const std::string& roadmap_override,
                       const std::string& out_path, const Progress& progress = {});

}  // namespace ctr::session
