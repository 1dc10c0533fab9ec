#pragma once
// The real-time session (APP.md 2): `ctrguide session (--sim | --port DEV | --keyboard)`.
//
//   device (serial driver on a port, or on the pty of a SimulatedDevice; or the keyboard)
//     --STATE--> haptic loop thread (1 kHz, RT request; HapticTick: mapping, GVF + FRVF)
//                  | set_point channel --(session thread relays)--> IK pool threads
//                  | every tick (LoopTick, lock-free SPSC) --> session thread (1 kHz)
//     <--FORCE--   ^ path (TripleBuffer) and IK snapshot (Seqlock) <-- session thread
//   session thread: SessionEngine::stepExternal per loop tick (actions, supervisor, robot,
//                   targets, planner on request), the session log v2, the simulated operator
//                   (its hand intent into the SimulatedDevice), path publication, latency probe
//   calling thread: starts and stops them, re-arms the device after a fault, watches failures;
//                   with a UI (RealtimeOptions::ui_frame, the window) it draws one UI frame
//                   per supervision step instead of sleeping (GLFW needs the main thread)
//   UI <-> session thread: LiveChannels (live.h): snapshots out, actions in, lock free
//
// Every thread's failure reaches the calling thread: the session ends, forces off, the log
// keeps what was written (its summary says why) and runRealtime throws std::runtime_error.
// Bad input (a fault list that does not parse, --fault without --sim): SessionConfigError.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/haptics/loop.h"
#include "ctr/session/live.h"
#include "ctr/session/session.h"

namespace ctr::session {

/// What a real-time session measured (the log's summary holds the same).
struct RealtimeStats {
  haptics::LoopStats loop;         ///< tick compute time, wake-up latency, period, overruns
  std::string grant;               ///< what the loop thread was granted (SCHED_FIFO, mlockall, CPU)
  int ik_threads = 0;              ///< IK pool threads
  long ik_improvements = 0;        ///< the pool's cost improvements
  long ik_reports = 0;             ///< the pool's reports (each one publishes a snapshot)
  std::uint64_t ticks_lost = 0;    ///< loop ticks the session thread never saw (sink full)
  std::uint64_t session_late = 0;  ///< session thread wake-ups more than 5 ms late
  int arms = 0;                    ///< successful ARMs (the first included)
  int rearm_attempts = 0;          ///< ARMs tried after a fault
  /// Latency probes (RealtimeOptions::script): from the loop tick at which the set-point
  /// first moved after a scripted step to the first IK snapshot with a cost improvement against
  /// that set-point (or a newer one), and to the first robot step that moved its tip [s].
  std::vector<double> ik_latency_s, robot_latency_s;
  int probes = 0, probes_timed_out = 0;
  int probes_faulted = 0;  ///< probes dropped because a device fault held the robot meanwhile
  std::string failure;     ///< why the session ended early (empty: it did not)
  /// Quantile q in [0, 1] of v (0 when empty).
  static double quantile(std::vector<double> v, double q);
};

struct RealtimeOptions {
  /// Raised from outside (SIGINT/SIGTERM in the command): the session ends at the next tick
  /// and keeps its log. Null: not stoppable.
  const std::atomic<bool>* stop = nullptr;
  int ik_threads = 0;              ///< 0: hardware cores - 1, at least 1
  RealtimeStats* stats = nullptr;  ///< filled when the session ends (also on failure)
  bool request_realtime = true;    ///< false: the loop asks for no SCHED_FIFO/mlockall/CPU
  double rearm_delay_s = 0.1;      ///< a fault's device must send states this long to re-arm
  /// Session seconds done, planned; false stops (calling thread, about once a second).
  Progress progress;
  /// A scripted hand (--sim only) instead of the operator's: each session tick, the intent
  /// (device frame) at session time t_s. Returns true at the tick a set-point step starts (a
  /// latency probe begins there). The operator still asks for plans (its actions are kept).
  std::function<bool(double t_s, Eigen::Vector3d& x_i, Eigen::Vector3d& v_i)> script;
  /// A UI's channels (live.h): the session thread publishes a LiveSnapshot every tick and the
  /// path when it changes, and takes the UI's actions at its next tick. Null: no UI.
  LiveChannels* live = nullptr;
  /// Called on the calling thread in place of the supervision loop's 10 ms sleep (one UI frame
  /// paces it; it must not block for long: re-arming waits for it). false: end the session
  /// (counted as stopped, like options.stop). Null: the plain sleep.
  std::function<bool()> ui_frame;
};

/// Runs a real-time session on setup.config.device ("sim", "port:<dev>", "keyboard") until
/// setup.config.seconds of session time, every target done, or options.stop. faults: the
/// simulated device's fault list (haptics::parseFaultSpecs; --sim only). The log (v2) is
/// written by the session thread; its summary adds the loop's statistics.
RunResult runRealtime(SessionSetup& setup, const std::string& log_path, const std::string& faults,
                      const RealtimeOptions& options = {});

}  // namespace ctr::session
