#include "ctr/session/engine.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ctr/planner/planner.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/session/guidance.h"
#include "ctr/session/plan_improver.h"

namespace ctr::session {
namespace {

void copy3(const Eigen::Vector3d& v, Vec3& out) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

// The hand starts at the device origin; the mapping's offset puts the set-point there at the
// robot's tip (the forbidden region is the anatomy in world, so the hand starts in free space).
SessionOptions alignMapping(SessionOptions o, const Robot& robot) {
  o.tick.mapping.offset_W = robot.tipW();
  return o;
}

}  // namespace

const char* toString(Mode m) { return m == Mode::kGuided ? "guided" : "free"; }

SessionEngine::SessionEngine(EngineModels models, const Eigen::VectorXd& q_start,
                             SessionOptions options, SessionLogWriter* log)
    : models_(std::move(models)),
      options_(options),
      log_(log),
      robot_(models_.problem, q_start, options.limits),
      haptic_(alignMapping(options, robot_).tick, models_.surface),
      ik_(models_.problem, q_start, robot_.tipW(), options.ik),
      path_(std::make_unique<haptics::GuidancePath>()),
      mode_(options.mode) {
  options_ = alignMapping(options_, robot_);
  out_.p_W = robot_.tipW();
  done_.assign(models_.targets_W.size(), 0);
  current_ = models_.targets_W.empty() ? -1 : 0;
  if (models_.problem->robot->numSections() + models_.problem->robot->numTubes() >
      core::kMaxJoints) {
    throw std::invalid_argument("SessionEngine: more joints than a session log holds");
  }
}

SessionEngine::~SessionEngine() = default;

void SessionEngine::emit(Event e) {
  e.tick = static_cast<std::uint64_t>(tick_);
  if (log_) log_->event(e);
}

void SessionEngine::note(EventKind kind, int target, int code, const std::string& text) {
  Event e;
  e.kind = kind;
  e.target = target;
  e.code = code;
  e.text = text;
  emit(std::move(e));
}

void SessionEngine::clearGuidance() {
  if (path_->n == 0 && path_target_ < 0) return;
  path_->n = 0;
  path_->id = 0;
  route_.p_W.clear();
  route_.q_warm.clear();
  path_target_ = -1;
}

void SessionEngine::advanceTarget(int from) {
  const int n = static_cast<int>(models_.targets_W.size());
  current_ = -1;
  for (int k = 1; k <= n; ++k) {
    const int i = (from + k) % n;
    if (!done_[static_cast<std::size_t>(i)] && i > from) {
      current_ = i;
      break;
    }
  }
  if (current_ < 0) {  // wrap: targets given up earlier come round again
    for (int i = 0; i < n; ++i) {
      if (!done_[static_cast<std::size_t>(i)] && i != from) {
        current_ = i;
        break;
      }
    }
  }
  settled_ = 0;
  clearGuidance();
}

void SessionEngine::requestPlan() {
  Event e;
  e.kind = EventKind::kPlan;
  e.target = current_;
  if (current_ < 0 || !models_.planner) {
    e.code = -1;
    e.text = current_ < 0 ? "no target left" : "no roadmap: plans need --roadmap";
    emit(std::move(e));
    return;
  }
  const int ns = models_.problem->robot->numSections();
  const int nt = models_.problem->robot->numTubes();
  planner::Configuration c;
  c.phi = robot_.q().head(ns);
  c.alpha_tip = robot_.q().tail(nt);
  c.alpha_base = robot_.alphaBase();
  c.p_WTip = robot_.tipW();
  const Eigen::Vector3d& target = models_.targets_W[static_cast<std::size_t>(current_)];
  planner::PlanResult r =
      improver_ ? models_.planner->planRaw(c, target) : models_.planner->plan(c, target);
  e.code = static_cast<int>(r.status);
  e.text = std::string("status=") + planner::toString(r.status) +
           " source=" + planner::toString(r.source_method) +
           " vertices=" + std::to_string(r.path_vertices.size()) +
           " length_mm=" + std::to_string(r.path_length * 1e3);
  if (improver_) e.text += " stage=raw";
  clearGuidance();
  const bool found = r.status == planner::PlanStatus::kFound && r.samples.size() >= 2;
  if (found) {
    if (first_path_length_ < 0) first_path_length_ = r.path_length;
    publishPlan(r, e);
    path_target_ = current_;
  }
  emit(std::move(e));
  if (found && improver_) improver_->submit(path_id_, std::move(r));
}

void SessionEngine::publishPlan(const planner::PlanResult& r, Event& e) {
  const int ns = models_.problem->robot->numSections();
  const int nt = models_.problem->robot->numTubes();
  hapticsGuidance(r, ++path_id_, time(), true, *path_);
  // The IK's warm starts and J_damp's reference: each sample's joint values (guidance.h).
  route_ = routeFromPlan(r, ns, nt);
  warm_.reset();
  for (int i = 0; i < path_->n; ++i) {
    const auto& p = path_->p_W[static_cast<std::size_t>(i)];
    e.path.push_back({p[0], p[1], p[2]});
  }
}

void SessionEngine::pollImprover() {
  if (!improver_ || path_->n == 0) return;
  std::optional<planner::PlanResult> r = improver_->take(path_id_);
  if (!r || !r->improved || r->samples.size() < 2) return;  // the first stage's path stays
  Event e;
  e.kind = EventKind::kPlan;
  e.target = path_target_;
  e.code = static_cast<int>(r->status);
  e.text = std::string("status=") + planner::toString(r->status) + " stage=improved" +
           " length_mm=" + std::to_string(r->path_length * 1e3) +
           " raw_length_mm=" + std::to_string(r->raw_path_length * 1e3) +
           " improve_ms=" + std::to_string(r->times.improve_s * 1e3);
  publishPlan(*r, e);
  emit(std::move(e));
}

void SessionEngine::apply(const ActionRequest& a) {
  Event e;
  e.kind = EventKind::kAction;
  e.action = a.action;
  e.source = a.source;
  e.target = current_;
  if (a.action == Action::kSelectTarget) e.code = a.target;
  emit(e);
  switch (a.action) {
    case Action::kClutchOn:
      clutch_ = true;
      break;
    case Action::kClutchOff:
      clutch_ = false;
      break;
    case Action::kRequestPlan:
      if (mode_ == Mode::kGuided) {
        requestPlan();
      } else {
        note(EventKind::kNote, current_, 0, "plan request ignored in free mode");
      }
      break;
    case Action::kNextTarget:
      if (current_ >= 0) {
        Event g;
        g.kind = EventKind::kTargetGivenUp;
        g.target = current_;
        g.source = a.source;
        emit(g);
        ++given_up_;
        advanceTarget(current_);
      }
      break;
    case Action::kPreviousTarget: {
      const int n = static_cast<int>(models_.targets_W.size());
      for (int k = 1; k < n && current_ >= 0; ++k) {
        const int i = (current_ - k + n) % n;
        if (!done_[static_cast<std::size_t>(i)]) {
          current_ = i;
          settled_ = 0;
          clearGuidance();
          break;
        }
      }
      break;
    }
    case Action::kSelectTarget: {
      // A pending target only (a reached one stays done); guidance to the old one ends.
      const int n = static_cast<int>(models_.targets_W.size());
      if (a.target >= 0 && a.target < n && current_ >= 0 &&
          !done_[static_cast<std::size_t>(a.target)] && a.target != current_) {
        current_ = a.target;
        settled_ = 0;
        clearGuidance();
      }
      break;
    }
    case Action::kSwitchMode:
      mode_ = mode_ == Mode::kFree ? Mode::kGuided : Mode::kFree;
      clearGuidance();
      break;
    case Action::kStop:
    case Action::kNone:
      break;
  }
}

bool SessionEngine::begin(const DeviceInput& in, const std::vector<ActionRequest>& actions) {
  pollImprover();
  for (const ActionRequest& a : actions) apply(a);
  // Device buttons act on their press.
  const std::uint32_t pressed = in.device.buttons & ~prev_buttons_;
  prev_buttons_ = in.device.buttons;
  if (pressed & options_.plan_button) apply({Action::kRequestPlan, ActionSource::kButton});
  if (pressed & options_.next_button) apply({Action::kNextTarget, ActionSource::kButton});
  if (pressed & options_.mode_button) apply({Action::kSwitchMode, ActionSource::kButton});
  if (in.fault != prev_fault_) {
    note(EventKind::kFault, -1, static_cast<int>(in.fault),
         in.fault ? "device fault: forces off, robot holds" : "device fault cleared");
    if (in.fault) ++faults_;
    prev_fault_ = in.fault;
  }
  return in.fault == 0 && in.armed;
}

void SessionEngine::step(const DeviceInput& in, const std::vector<ActionRequest>& actions) {
  const bool device_ok = begin(in, actions);
  // 1. Haptic tick: set-point and forces.
  haptics::TickInput ti;
  ti.t_s = time();
  ti.dt = options_.dt;
  ti.p_D = Eigen::Vector3d(in.device.p_D[0], in.device.p_D[1], in.device.p_D[2]);
  ti.buttons = in.device.buttons | (clutch_ ? options_.tick.clutch_button : 0u);
  ti.armed = device_ok;
  ti.fresh = in.fresh;
  ti.path = path_->n >= 2 ? path_.get() : nullptr;
  ti.ik = nullptr;
  haptic_.step(ti, out_);
  if (!device_ok) {
    out_.f_D.setZero();
    out_.f_gvf_D.setZero();
    out_.f_frvf_D.setZero();
  }

  // 2. IK towards the set-point, guided by the published path (det_ik.h).
  ik_.stepGuided(tick_, out_.p_W, route_, warm_, robot_.tipW());
  const ik::Evaluation& ie = ik_.evaluation();
  IkView& v = ikv_;  // reused: no allocation per tick once sized
  v.q = ik_.qOpt();
  v.alpha_base = ik_.alphaBaseOpt();
  v.tip_W = ie.p_WTip;
  v.error = ie.error;
  v.cost = ie.cost;
  v.d_col = ie.d_col;
  v.d_sta = ie.d_sta;
  v.safe = ie.safe;
  v.improvements = static_cast<std::uint64_t>(ik_.improvements());
  v.age_s = 0.0;  // the IK ran this tick
  v.eval = &ie;
  finish(in, device_ok, v);
}

void SessionEngine::stepExternal(const DeviceInput& in, const haptics::TickOutput& loop_out,
                                 const core::IkSnapshot& ik, double ik_age_s,
                                 const std::vector<ActionRequest>& actions) {
  const bool device_ok = begin(in, actions);
  out_ = loop_out;
  IkView& v = ikv_;  // reused: no allocation per tick once sized
  v.q = Eigen::Map<const Eigen::VectorXd>(ik.q_opt.data(), ik.n_q);
  v.alpha_base = Eigen::Map<const Eigen::VectorXd>(ik.alpha_base.data(), ik.n_tubes);
  v.tip_W = Eigen::Vector3d(ik.p_W_tip[0], ik.p_W_tip[1], ik.p_W_tip[2]);
  v.error = ik.error;
  v.cost = ik.cost;
  v.d_col = ik.d_col;
  v.d_sta = ik.d_sta;
  // Nothing published yet (seq 0) or another robot's size: not a usable output.
  v.safe = ik.safe && ik.seq != 0 && ik.n_q == robot_.q().size();
  if (!v.safe) v.q = robot_.q(), v.alpha_base = robot_.alphaBase();
  v.improvements = ik.improvements;
  v.age_s = ik_age_s;
  v.eval = nullptr;
  finish(in, device_ok, v);
}

void SessionEngine::finish(const DeviceInput& in, bool device_ok, const IkView& v) {
  // 3. Supervisor and robot.
  std::uint32_t sup = 0;
  if (v.age_s > options_.ik_stale_s) sup |= kSupIkStale;
  if (!v.safe) sup |= kSupIkUnsafe;
  if (!device_ok) sup |= kSupDeviceFault;
  const bool go = sup == 0;
  const RobotStep rs = v.eval != nullptr ? robot_.step(v.q, v.alpha_base, *v.eval, go, options_.dt)
                                         : robot_.step(v.q, v.alpha_base, go, options_.dt);
  if (rs == RobotStep::kHeldOrder || rs == RobotStep::kHeldUnsafe) sup |= kSupRobotHeld;
  const Eigen::Vector3d& tip = robot_.tipW();
  if (path_->n >= 2) {
    double d2 = (route_.p_W.front() - tip).squaredNorm();
    for (const Eigen::Vector3d& p : route_.p_W) d2 = std::min(d2, (p - tip).squaredNorm());
    if (std::sqrt(d2) > options_.off_path_limit) {
      sup |= kSupOffPath;
      note(EventKind::kSupervisor, current_, static_cast<int>(kSupOffPath),
           "robot off the guidance path by more than " +
               std::to_string(options_.off_path_limit * 1e3) + " mm: guidance off");
      clearGuidance();
    } else {
      sup |= kSupGuidance;
    }
  }
  const std::uint32_t kChange = kSupIkStale | kSupIkUnsafe | kSupDeviceFault;
  if ((sup & kChange) != (prev_sup_ & kChange)) {
    note(EventKind::kSupervisor, current_, static_cast<int>(sup & kChange),
         (sup & kChange) == 0
             ? "robot follows q_opt again"
             : std::string("robot holds:") + ((sup & kSupIkStale) ? " ik_stale" : "") +
                   ((sup & kSupIkUnsafe) ? " ik_unsafe" : "") +
                   ((sup & kSupDeviceFault) ? " device_fault" : ""));
  }
  prev_sup_ = sup;

  // 4. Targets: reached when the robot's tip stays within reach_radius for reach_hold_s.
  if (current_ >= 0) {
    const Eigen::Vector3d& t = models_.targets_W[static_cast<std::size_t>(current_)];
    settled_ = (t - tip).norm() <= options_.reach_radius ? settled_ + options_.dt : 0.0;
    if (settled_ >= options_.reach_hold_s - 1e-12) {
      note(EventKind::kTargetReached, current_, 0, "cauterised");
      done_[static_cast<std::size_t>(current_)] = 1;
      ++reached_;
      advanceTarget(current_);
    }
  }

  // 5. The record.
  SessionRecord& r = rec_;
  r = SessionRecord{};
  r.tick = static_cast<std::uint64_t>(tick_);
  r.t_s = time();
  r.latency_s = in.latency_s;
  r.device = in.device;
  r.fault = in.fault;
  r.armed = in.armed ? 1 : 0;
  r.fresh = in.fresh ? 1 : 0;
  haptics::setTickOutput(r, out_);
  r.ik_improvements = v.improvements;
  r.ik_age_s = v.age_s;
  copy3(v.tip_W, r.ik_tip_W);
  r.ik_error = v.error;
  r.ik_cost = v.cost;
  r.ik_d_col = v.d_col;
  r.ik_d_sta = v.d_sta;
  r.ik_safe = v.safe ? 1 : 0;
  r.n_q = static_cast<std::int32_t>(robot_.q().size());
  for (int i = 0; i < r.n_q; ++i) {
    r.ik_q[static_cast<std::size_t>(i)] = v.q[i];
    r.robot_q[static_cast<std::size_t>(i)] = robot_.q()[i];
  }
  copy3(tip, r.robot_tip_W);
  r.robot_d_col = robot_.evaluation().d_col;
  r.robot_d_sta = robot_.evaluation().d_sta;
  r.robot_step = static_cast<std::uint8_t>(rs);
  r.mode = static_cast<std::uint8_t>(mode_);
  r.target = current_;
  r.targets_done = reached_;
  r.supervisor = sup;
  r.path_id = path_->n >= 2 ? path_->id : 0;
  if (models_.tips) {
    const Eigen::Vector3d p_B = models_.problem->X_WB.inverse() * out_.p_W;
    models_.tips->nearest(p_B.data(), options_.workspace_radius, 1, tip_hits_);
    r.sp_in_workspace = tip_hits_.empty() ? 0 : 1;
  } else {
    r.sp_in_workspace = 1;
  }
  if (log_) log_->append(r);
  ++tick_;
}

}  // namespace ctr::session
