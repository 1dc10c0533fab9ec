#include "ctr/kinematics/tip_to_base.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "ctr/core/units.h"
#include "pass_core.h"

namespace ctr::kinematics {

double wrapTwoPi(double a) {
  a = std::fmod(a, 2.0 * core::kPi);
  if (a < 0) a += 2.0 * core::kPi;
  return a >= 2.0 * core::kPi ? 0.0 : a;
}

KinematicsData::KinematicsData(const RobotModel& model, double min_arc_step_in) {
  if (!(min_arc_step_in > 0))
    throw std::invalid_argument("KinematicsData: min_arc_step must be > 0");
  const int n = model.numTubes();
  s_end = Eigen::VectorXd::Zero(n);
  alpha_tip = Eigen::VectorXd::Zero(n);
  alpha_base = Eigen::VectorXd::Zero(n);
  J_TB = Eigen::MatrixXd::Identity(n, n);
  min_arc_step = min_arc_step_in;
  capacity = static_cast<int>(std::ceil(model.maxReach() / min_arc_step)) + 2 * n + 8;
  steps.resize(capacity);
  s.resize(capacity + 1);
  p_BC.resize(capacity + 1);
  R_BC.resize(capacity + 1);
  radius.resize(capacity + 1);
  psi.resize(static_cast<std::size_t>(capacity + 1) * n);
}

namespace {

// Determinant of a small row-major matrix by Gaussian elimination with partial pivoting
// (no allocation, unlike Eigen's dynamic-size LU).
double smallDeterminant(double* A, int n) {
  double det = 1;
  for (int c = 0; c < n; ++c) {
    int piv = c;
    for (int r = c + 1; r < n; ++r)
      if (std::abs(A[r * n + c]) > std::abs(A[piv * n + c])) piv = r;
    if (A[piv * n + c] == 0) return 0;
    if (piv != c) {
      for (int j = 0; j < n; ++j) std::swap(A[c * n + j], A[piv * n + j]);
      det = -det;
    }
    det *= A[c * n + c];
    for (int r = c + 1; r < n; ++r) {
      const double f = A[r * n + c] / A[c * n + c];
      for (int j = c; j < n; ++j) A[r * n + j] -= f * A[c * n + j];
    }
  }
  return det;
}

}  // namespace

void solveTipToBase(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& s_end,
                    const Eigen::Ref<const Eigen::VectorXd>& alpha_tip, const PassOptions& options,
                    KinematicsData& data) {
  const int n = model.numTubes();
  if (options.jacobian_column >= n)
    throw std::invalid_argument("solveTipToBase: jacobian_column beyond the robot's tubes");
  if (options.arc_step < data.min_arc_step * (1 - 1e-12))
    throw std::invalid_argument("solveTipToBase: arc step below the KinematicsData's minimum");
  data.s_end = s_end;
  data.alpha_tip = alpha_tip;

  static_assert(sizeof(KinematicsData::Step) == 4 * sizeof(double), "Step layout");
  KinematicsData::Step* st = data.steps.data();
  const detail::StepArrays<double> arrays{&st->len,    &st->ux, &st->uy,
                                          &st->radius, 4,       data.capacity};
  detail::Variations var;
  double J[detail::kMaxTubes * detail::kMaxTubes];
  double ab[detail::kMaxTubes];
  const int ns = detail::torsionPass<double>(
      model, s_end.data(), alpha_tip.data(), options.arc_step, ab, arrays,
      options.jacobian ? &var : nullptr, J, options.twist ? data.psi.data() : nullptr,
      options.jacobian_column);
  if (ns < 0) throw std::length_error("solveTipToBase: more steps than the KinematicsData holds");
  data.num_steps = ns;
  if (options.twist) {  // reorder nodes base-to-tip
    for (int a = 0, b = ns; a < b; ++a, --b)
      for (int i = 0; i < n; ++i) std::swap(data.psi[a * n + i], data.psi[b * n + i]);
  }
  for (int i = 0; i < n; ++i) data.alpha_base[i] = ab[i];
  if (options.jacobian) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) data.J_TB(i, j) = J[i * n + j];
    data.S = options.jacobian_column < 0 ? smallDeterminant(J, n)
                                         : std::numeric_limits<double>::quiet_NaN();
  }
  if (!options.shape) {
    data.num_points = 0;
    return;
  }
  // Shape from the base outwards. Node idx ends step ns - idx (steps are stored tip to base).
  double R[9], p[3];
  const bool frames = options.frames;
  const double r_base = ns > 0 ? st[ns - 1].radius : model.tube(n - 1).outer_radius;
  detail::shapePass<double>(arrays, ns, R, p,
                            [&](int idx, double s_arc, const double* Rn, const double* pn) {
                              data.s[idx] = s_arc;
                              data.p_BC[idx] = Eigen::Vector3d(pn[0], pn[1], pn[2]);
                              data.radius[idx] = idx == 0 ? r_base : st[ns - idx].radius;
                              if (frames) {
                                Eigen::Matrix3d& Rm = data.R_BC[idx];
                                for (int r = 0; r < 3; ++r)
                                  for (int c = 0; c < 3; ++c) Rm(r, c) = Rn[3 * r + c];
                              }
                            });
  data.num_points = ns + 1;
  data.p_BTip = Eigen::Vector3d(p[0], p[1], p[2]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) data.R_BTip(r, c) = R[3 * r + c];
}

}  // namespace ctr::kinematics
