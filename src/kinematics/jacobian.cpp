// Tip Jacobians by forward-mode automatic differentiation (Eigen's AutoDiffScalar) through the
// same templated pass as the fast path: exact derivatives of the discrete model, computed by a
// different method than the variational equations (so each checks the other in tests).
#include "ctr/kinematics/jacobian.h"

#include <vector>

#include <Eigen/Dense>
#include <unsupported/Eigen/AutoDiff>

#include "pass_core.h"

namespace ctr::kinematics {

namespace {
using Deriv = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 2 * detail::kMaxTubes, 1>;
using AD = Eigen::AutoDiffScalar<Deriv>;
}  // namespace

Eigen::MatrixXd TipJacobians::jointJacobian() const {
  const Eigen::MatrixXd J_inv = J_TB.inverse();
  Eigen::MatrixXd J(3, dp_dphi_tip.cols() + dp_dalpha_tip.cols());
  // At fixed alpha^B, phi moves the tip angles by -J_TB^{-1} d alpha^B/d phi.
  J.leftCols(dp_dphi_tip.cols()) = dp_dphi_tip - dp_dalpha_tip * J_inv * dalphaB_dphi;
  J.rightCols(dp_dalpha_tip.cols()) = dp_dalpha_tip * J_inv;
  return J;
}

TipJacobians tipJacobians(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& phi,
                          const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, double arc_step) {
  const int ns = model.numSections(), n = model.numTubes(), nv = ns + n;
  std::vector<AD> phi_ad(ns), s_end(n), tip(n), alpha_base(n);
  for (int k = 0; k < ns; ++k) phi_ad[k] = AD(phi[k], nv, k);
  for (int i = 0; i < n; ++i) tip[i] = AD(alpha_tip[i], nv, ns + i);
  AD base(0.0, Deriv::Zero(nv));
  for (int k = ns - 1; k >= 0; --k) {
    const AD end = base + phi_ad[k];
    for (int j = 0; j < model.section(k).num_tubes; ++j)
      s_end[model.section(k).first_tube + j] = end;
    base = end;
  }
  const int cap = static_cast<int>(std::ceil(model.maxReach() / arc_step)) + 2 * n + 8;
  std::vector<AD> len(cap), ux(cap), uy(cap);
  std::vector<double> radius(cap);
  const detail::StepArrays<AD> arrays{len.data(), ux.data(), uy.data(), radius.data(), 1, cap};
  const int steps = detail::torsionPass<AD>(model, s_end.data(), tip.data(), arc_step,
                                            alpha_base.data(), arrays, nullptr, nullptr);
  AD R[9], p[3];
  detail::shapePass<AD>(arrays, steps, R, p, [](int, const AD&, const AD*, const AD*) {});
  TipJacobians J;
  J.p_BTip = Eigen::Vector3d(p[0].value(), p[1].value(), p[2].value());
  J.dp_dphi_tip.resize(3, ns);
  J.dp_dalpha_tip.resize(3, n);
  J.dalphaB_dphi.resize(n, ns);
  J.J_TB.resize(n, n);
  for (int r = 0; r < 3; ++r) {
    Deriv d = p[r].derivatives();
    if (d.size() != nv) d = Deriv::Zero(nv);
    J.dp_dphi_tip.row(r) = d.head(ns).transpose();
    J.dp_dalpha_tip.row(r) = d.tail(n).transpose();
  }
  for (int i = 0; i < n; ++i) {
    Deriv d = alpha_base[i].derivatives();
    if (d.size() != nv) d = Deriv::Zero(nv);
    J.dalphaB_dphi.row(i) = d.head(ns).transpose();
    J.J_TB.row(i) = d.tail(n).transpose();
  }
  return J;
}

}  // namespace ctr::kinematics
