#pragma once
// The session engine (APP.md 2): one tick of the whole system at 1 kHz, in one place, so that a
// deterministic session, its headless replay and the study run the same code.
//
//   device state ---> haptic tick (mapping, GVF + FRVF forces) ---> set-point
//                     IK (fixed schedule, det_ik.h) ---> q_opt ---> robot (rate limits, holds)
//                     supervisor, targets (reach: within 1 mm for 0.3 s), planner on request
//                     ---> SessionRecord + Events ---> session log v2
//
// [decision] Deterministic: the engine owns its clock (tick * dt), runs the IK and the planner
// on the calling thread and reads no wall clock, so a session is a pure function of its inputs
// (device states, actions) and seeds; `ctrguide replay` feeds a log's inputs back through it.
// The real-time session (realtime.h) runs the loop and the IK pool on their own threads and
// shares the supervisor, targets and log of this engine.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ctr/core/snapshots.h"
#include "ctr/haptics/channels.h"
#include "ctr/haptics/tick.h"
#include "ctr/ik/cost.h"
#include "ctr/session/det_ik.h"
#include "ctr/session/guidance.h"
#include "ctr/session/robot.h"
#include "ctr/session/session_log.h"
#include "ctr/session/warm_start.h"

namespace ctr::planner {
class Planner;
struct PlanResult;
}  // namespace ctr::planner
namespace ctr::roadmap {
class TipIndex;
}

namespace ctr::session {

class PlanImprover;

enum class Mode : std::uint8_t { kFree = 0, kGuided = 1 };
const char* toString(Mode m);

struct SessionOptions {
  Mode mode = Mode::kFree;         ///< mode at the start
  double dt = 1e-3;                ///< tick [s]
  double reach_radius = 1e-3;      ///< a target is reached with the tip within this [m] ...
  double reach_hold_s = 0.3;       ///< ... for this long [s]
  double ik_stale_s = 0.05;        ///< older IK output: the robot holds [s]
  double off_path_limit = 5e-3;    ///< robot tip farther from the path: guidance off [m]
  double workspace_radius = 2e-3;  ///< metric v: set-point within this of a roadmap tip [m]
  RateLimits limits;
  DetIkOptions ik;
  haptics::TickConfig tick;  ///< mapping offset is set so that the hand starts at the tip
  /// Device buttons that act on an edge (press): request a plan, next target, switch mode.
  std::uint32_t plan_button = 1u << 0;
  std::uint32_t next_button = 1u << 2;
  std::uint32_t mode_button = 1u << 3;
};

/// What the device reported this tick (the replayed inputs).
struct DeviceInput {
  core::DeviceSample device;  ///< p_D, v_D, buttons, status, seq as the device sent them
  std::uint32_t fault = 0;
  bool armed = true, fresh = true;
  double latency_s = 0;
};

/// An action from a key, the UI or an operator (device buttons become actions inside step()).
struct ActionRequest {
  Action action = Action::kNone;
  ActionSource source = ActionSource::kKey;
  std::int32_t target = -1;  ///< kSelectTarget: which target (logged as the event's code)
};

/// Everything the engine needs; models are shared read-only.
struct EngineModels {
  std::shared_ptr<const ik::IkProblem> problem;  ///< robot, anatomy (d_col), X_WB
  std::shared_ptr<const haptics::NearestSurface>
      surface;                                      ///< forbidden region (world), may be null
  std::vector<Eigen::Vector3d> targets_W;           ///< the task's targets, in order
  std::shared_ptr<const planner::Planner> planner;  ///< null: no guided plans
  std::shared_ptr<const roadmap::TipIndex> tips;    ///< roadmap tips (base frame), may be null
};

class SessionEngine {
 public:
  /// q_start = [phi, alpha^T] (must be safe). log may be null.
  SessionEngine(EngineModels models, const Eigen::VectorXd& q_start, SessionOptions options,
                SessionLogWriter* log);
  ~SessionEngine();
  SessionEngine(const SessionEngine&) = delete;
  SessionEngine& operator=(const SessionEngine&) = delete;

  /// One tick: actions first (in order), then the device state through the whole system.
  void step(const DeviceInput& in, const std::vector<ActionRequest>& actions);
  /// One tick of the real-time session (realtime.h): the haptic loop's output and the IK
  /// pool's latest snapshot (ik_age_s old) were computed on their own threads; the engine does
  /// the rest (actions, supervisor, robot, targets, record). Publishing path() to the loop and
  /// the pool is the caller's.
  void stepExternal(const DeviceInput& in, const haptics::TickOutput& loop_out,
                    const core::IkSnapshot& ik, double ik_age_s,
                    const std::vector<ActionRequest>& actions);

  long tick() const { return tick_; }
  double time() const { return tick_ * options_.dt; }
  bool done() const { return current_ < 0; }
  int currentTarget() const { return current_; }
  /// Whether target i has been reached.
  bool targetDone(int i) const {
    return i >= 0 && i < static_cast<int>(done_.size()) && done_[static_cast<std::size_t>(i)];
  }
  int targetsReached() const { return reached_; }
  int targetsGivenUp() const { return given_up_; }
  int faults() const { return faults_; }
  Mode mode() const { return mode_; }
  const SessionRecord& last() const { return rec_; }
  const Eigen::Vector3d& robotTipW() const { return robot_.tipW(); }
  const Eigen::Vector3d& setPointW() const { return out_.p_W; }
  const Eigen::Vector3d& forceD() const { return out_.f_D; }
  /// The published guidance path (n = 0: none).
  const haptics::GuidancePath& path() const { return *path_; }
  /// The target the published path leads to (-1: none).
  int pathTarget() const { return path_target_; }
  /// Tip length of the first guidance path a plan published in this session [m]; -1: none.
  double firstPathLength() const { return first_path_length_; }
  /// The published path's plan samples [m] and the joint values [phi, alpha^T] of each one's
  /// nearest path vertex (empty: none): the real-time session's IK pool warm-starts from them.
  /// The published path's guidance route (guidance.h; empty without one).
  const GuidanceRoute& route() const { return route_; }
  const haptics::MappingParams& mapping() const { return options_.tick.mapping; }
  const std::vector<Eigen::Vector3d>& targets() const { return models_.targets_W; }
  const Robot& robot() const { return robot_; }
  const SessionOptions& options() const { return options_; }
  /// Writes an event into the log (operators' notes, faults found by the caller).
  void note(EventKind kind, int target, int code, const std::string& text);
  /// With an improver (plan_improver.h; it must outlive the engine, null: none, the default)
  /// a plan request publishes the planner's first stage at once (its kPlan event says
  /// "stage=raw") and hands it to the improver; the improved path replaces it on the first
  /// tick after it is ready (a kPlan event "stage=improved"), unless the path was replaced or
  /// cleared meanwhile. Without one both stages run inline (Planner::plan), as deterministic
  /// sessions and replay do.
  void setPlanImprover(PlanImprover* improver) { improver_ = improver; }

 private:
  /// The IK output a tick uses (this thread's schedule, or the pool's snapshot).
  struct IkView {
    Eigen::VectorXd q, alpha_base;
    Eigen::Vector3d tip_W = Eigen::Vector3d::Zero();
    double error = 0, cost = 0, d_col = 0, d_sta = 0, age_s = 0;
    bool safe = false;
    std::uint64_t improvements = 0;
    const ik::Evaluation* eval = nullptr;  ///< q's evaluation when this thread has it
  };
  bool begin(const DeviceInput& in, const std::vector<ActionRequest>& actions);
  void finish(const DeviceInput& in, bool device_ok, const IkView& v);
  void apply(const ActionRequest& a);
  void requestPlan();
  /// Publishes a found plan (the haptic loop's path, the IK's route) as path ++path_id_.
  void publishPlan(const planner::PlanResult& r, Event& e);
  /// Publishes the improver's result for the published path, when it is ready.
  void pollImprover();
  void clearGuidance();
  void advanceTarget(int from);
  void emit(Event e);

  EngineModels models_;
  SessionOptions options_;
  SessionLogWriter* log_;
  Robot robot_;
  haptics::HapticTick haptic_;
  DeterministicIk ik_;
  std::unique_ptr<haptics::GuidancePath> path_;
  GuidanceRoute route_;   ///< the published path's samples and joint values
  WarmStartCursor warm_;  ///< the warm start's sample on route_
  PlanImprover* improver_ = nullptr;
  int path_target_ = -1;
  double first_path_length_ = -1;
  std::uint64_t path_id_ = 0;
  Mode mode_;
  long tick_ = 0;
  int current_ = 0, reached_ = 0, given_up_ = 0, faults_ = 0;
  std::vector<std::uint8_t> done_;
  double settled_ = 0;
  std::uint32_t prev_buttons_ = 0, prev_fault_ = 0, prev_sup_ = 0;
  bool clutch_ = false;
  haptics::TickOutput out_;
  SessionRecord rec_;
  std::vector<std::uint32_t> tip_hits_;
  IkView ikv_;
};

}  // namespace ctr::session
