#include "acceptance.h"

#include <cmath>
#include <random>

#include "ctr/core/units.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::scene::test {

AcceptanceStats sampleAcceptance(const Scene& scene, int n, double gamma, std::uint32_t seed,
                                 bool with_stability) {
  const kinematics::RobotModel& model = *scene.robot;
  const Thresholds& t = scene.thresholds;
  kinematics::KinematicsData data(model, t.arc_step_fk);
  kinematics::StabilityData sdata(model, t.arc_step_sta);
  kinematics::PassOptions pass;
  pass.arc_step = t.arc_step_fk;
  kinematics::StabilityOptions so;
  so.arc_step = t.arc_step_sta;
  so.angle_step = t.angle_step_sta;
  const anatomy::CollisionOptions co = collisionOptions(t, true);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  AcceptanceStats st;
  Eigen::VectorXd phi(model.numSections()), tip(model.numTubes());
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < model.numSections(); ++k)
      phi[k] = model.section(k).phi_max * std::pow(u(rng), gamma);  // (5): a power
    for (int k = 0; k < model.numTubes(); ++k) tip[k] = 2 * core::kPi * (u(rng) - 0.5);
    const Eigen::VectorXd s_end = model.tubeEndsFromPhi(phi);
    kinematics::solveTipToBase(model, s_end, tip, pass, data);
    ++st.samples;
    const double d = anatomy::collisionDistance(*scene.anatomy, scene.X_WB, data, co);
    if (d < t.d_col) continue;
    ++st.collision_ok;
    if (!with_stability) continue;
    const kinematics::StabilityResult r = kinematics::stabilityFast(model, s_end, tip, so, sdata);
    if (accepted(t, d, r.d_sta)) ++st.accepted;
  }
  return st;
}

}  // namespace ctr::scene::test
