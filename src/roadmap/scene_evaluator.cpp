#include "ctr/roadmap/scene_evaluator.h"

#include "ctr/anatomy/anatomy.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::roadmap {
namespace {

class SceneEvaluator final : public SampleEvaluator {
 public:
  explicit SceneEvaluator(const scene::Scene& s)
      : robot_(s.robot),
        anatomy_(s.anatomy),
        X_WB_(s.X_WB),
        th_(s.thresholds),
        kin_(*s.robot, s.thresholds.arc_step_fk),
        sta_(*s.robot, s.thresholds.arc_step_sta),
        s_end_(s.robot->numTubes()),
        tip_(s.robot->numTubes()) {}

  bool evaluate(const double* phi, const double* alpha_tip, const AcceptThresholds& thr,
                VertexRecord& out) override {
    return test(phi, alpha_tip, thr, out);
  }

  // The shape of test()'s pass (with the Jacobian) is the shape centreline()'s pass (without)
  // computes, bit for bit (SceneEvaluator.CentrelineOfTheTestIsTheCentreline); the stability
  // sweep works on its own data and leaves kin_ as the pass left it.
  bool evaluateWithCentreline(const double* phi, const double* alpha_tip,
                              const AcceptThresholds& thr, VertexRecord& out, double step,
                              std::vector<Eigen::Vector3d>& centreline_out) override {
    if (!test(phi, alpha_tip, thr, out)) return false;
    resamplePolyline(kin_.s.data(), kin_.p_BC.data(), kin_.num_points, step, centreline_out);
    return true;
  }

  void centreline(const double* phi, const double* alpha_tip, double step,
                  std::vector<Eigen::Vector3d>& out) override {
    shapePass(phi, alpha_tip, false);
    resamplePolyline(kin_.s.data(), kin_.p_BC.data(), kin_.num_points, step, out);
  }

 private:
  /// One tip-to-base pass with the shape (and J_TB when asked) into kin_, at eps_Arc,FK.
  void shapePass(const double* phi, const double* alpha_tip, bool jacobian) {
    const int nt = robot_->numTubes();
    for (int i = 0; i < nt; ++i) tip_[i] = alpha_tip[i];
    robot_->tubeEndsFromPhi(phi, s_end_.data());
    kinematics::PassOptions po;
    po.arc_step = th_.arc_step_fk;
    po.jacobian = jacobian;
    po.shape = true;
    kinematics::solveTipToBase(*robot_, s_end_, tip_, po, kin_);
  }

  bool test(const double* phi, const double* alpha_tip, const AcceptThresholds& thr,
            VertexRecord& out) {
    const int nt = robot_->numTubes();
    shapePass(phi, alpha_tip, true);
    if (!(kin_.S > 0)) return false;  // locally unstable: d_sta < 0 for sure
    anatomy::CollisionOptions co = scene::collisionOptions(th_, false);
    co.early_exit_below = thr.d_col;  // the stage's threshold (the coordinator may change it)
    const double d_col = anatomy::collisionDistance(*anatomy_, X_WB_, kin_, co);
    if (!(d_col >= thr.d_col)) return false;
    // Keep what the shape pass gave before the stability sweep reuses scratch.
    for (int i = 0; i < nt; ++i) out.alpha_base[i] = kin_.alpha_base[i];
    for (int k = 0; k < 3; ++k) out.tip[k] = kin_.p_BTip[k];
    kinematics::StabilityOptions so;
    so.arc_step = th_.arc_step_sta;
    so.angle_step = th_.angle_step_sta;
    // Only the decision matters for a rejected sample: the early-exit form (stabilityFast's
    // value when it accepts).
    const kinematics::StabilityDecision st =
        kinematics::stabilityAtLeast(*robot_, s_end_, tip_, thr.d_sta, so, sta_);
    if (!st.accepted) return false;
    out.d_col = static_cast<float>(d_col);
    out.d_sta = static_cast<float>(st.d_sta);
    return true;
  }

  std::shared_ptr<const kinematics::RobotModel> robot_;
  std::shared_ptr<const anatomy::Anatomy> anatomy_;
  Eigen::Isometry3d X_WB_;
  scene::Thresholds th_;
  kinematics::KinematicsData kin_;
  kinematics::StabilityData sta_;
  Eigen::VectorXd s_end_, tip_;  // scratch of this evaluator (one per thread): no per-sample alloc
};

}  // namespace

AcceptThresholds sceneThresholds(const scene::Scene& s) {
  return {s.thresholds.d_col, s.thresholds.d_sta};
}

SceneBuildDefaults sceneBuildDefaults(const scene::Scene& s) {
  SceneBuildDefaults d;
  d.thresholds = sceneThresholds(s);
  d.gammas = s.roadmap_gammas;
  if (!s.roadmap_edges.empty()) d.edges = parseEdgeRule(s.roadmap_edges);
  d.num_targets = s.targets_W.size();
  return d;
}

ExpectedIdentity sceneIdentity(const scene::Scene& s) {
  return {s.robot->hash(), s.anatomy->hash(), s.hash};
}

SamplingProblem sceneProblem(const scene::Scene& s) {
  SamplingProblem p;
  const auto& robot = *s.robot;
  p.dims = {robot.numSections(), robot.numTubes()};
  if (p.dims.num_sections > kMaxSections || p.dims.num_tubes > kMaxTubes) {
    throw std::invalid_argument("roadmap: robot has more sections/tubes than supported (8)");
  }
  for (int k = 0; k < robot.numSections(); ++k) p.phi_max.push_back(robot.section(k).phi_max);
  p.max_reach = robot.maxReach() * 1.05 + 1e-3;
  p.centreline_step = s.thresholds.arc_step_fk;
  p.robot_hash = robot.hash();
  p.anatomy_hash = s.anatomy->hash();
  p.scene_hash = s.hash;
  p.robot_name = robot.name();
  p.scene_name = s.name;
  const Eigen::Isometry3d X_BW = s.X_WB.inverse();
  for (const auto& t_W : s.targets_W) {
    const Eigen::Vector3d t_B = X_BW * t_W;
    p.targets_B.push_back({t_B.x(), t_B.y(), t_B.z()});
  }
  p.start_phi.assign(s.start_phi.data(), s.start_phi.data() + s.start_phi.size());
  p.start_alpha_tip.assign(s.start_alpha_tip.data(),
                           s.start_alpha_tip.data() + s.start_alpha_tip.size());
  const scene::Scene copy = s;
  p.make_evaluator = [copy]() { return std::make_unique<SceneEvaluator>(copy); };
  return p;
}

}  // namespace ctr::roadmap
