#include "ctr/session/guidance.h"

#include <algorithm>

namespace ctr::session {

std::shared_ptr<const core::GuidancePath> ikGuidance(const planner::PlanResult& plan,
                                                     const planner::Planner& planner) {
  if (plan.status != planner::PlanStatus::found) return nullptr;
  auto g = std::make_shared<core::GuidancePath>();
  const roadmap::Roadmap& rm = planner.roadmap();
  const int ns = rm.dims().num_sections, nt = rm.dims().num_tubes;
  const std::size_t n = std::min<std::size_t>(plan.path_vertices.size(), core::kMaxPathSamples);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t v = plan.path_vertices[j];
    const Eigen::Vector3d p = planner.X_WB() * Eigen::Vector3d(rm.tip(v));
    g->p_W[j] = {p.x(), p.y(), p.z()};
    const Eigen::VectorXd phi = rm.phi(v), alpha = rm.alphaTip(v);
    for (int k = 0; k < ns; ++k) g->q[j][k] = phi[k];
    for (int i = 0; i < nt; ++i) g->q[j][ns + i] = alpha[i];
  }
  g->n = static_cast<std::int32_t>(n);
  g->n_q = ns + nt;
  return g;
}

void hapticsGuidance(const planner::PlanResult& plan, std::uint64_t id, double t_s, bool follow,
                     core::GuidancePath& out) {
  out.id = id;
  out.t_s = t_s;
  out.follow = follow ? 1 : 0;
  out.approaching = 1;
  out.n = 0;
  out.n_q = 0;
  if (plan.status != planner::PlanStatus::found || plan.samples.size() < 2) return;
  const std::size_t m = plan.samples.size();
  const std::size_t n = std::min<std::size_t>(m, core::kMaxPathSamples);
  for (std::size_t j = 0; j < n; ++j) {
    // Even index spacing over the samples (they are evenly spaced in arc length), first and
    // last kept.
    const std::size_t i = n == m ? j : (j * (m - 1)) / (n - 1);
    const Eigen::Vector3d& p = plan.samples[i].p_W;
    out.p_W[j] = {p.x(), p.y(), p.z()};
  }
  out.n = static_cast<std::int32_t>(n);
}

}  // namespace ctr::session
