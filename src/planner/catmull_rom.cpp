#include "ctr/planner/catmull_rom.h"

#include <algorithm>
#include <cmath>

namespace ctr::planner {

Eigen::Vector3d catmullRomPoint(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, double alpha,
                                double u) {
  // Knots t_{i+1} = t_i + |P_{i+1} - P_i|^alpha (Yuksel et al. 2011), Barry-Goldman pyramid.
  const double t0 = 0.0;
  const double t1 = t0 + std::pow((p1 - p0).norm(), alpha);
  const double t2 = t1 + std::pow((p2 - p1).norm(), alpha);
  const double t3 = t2 + std::pow((p3 - p2).norm(), alpha);
  const double t = t1 + u * (t2 - t1);
  const Eigen::Vector3d a1 = ((t1 - t) * p0 + (t - t0) * p1) / (t1 - t0);
  const Eigen::Vector3d a2 = ((t2 - t) * p1 + (t - t1) * p2) / (t2 - t1);
  const Eigen::Vector3d a3 = ((t3 - t) * p2 + (t - t2) * p3) / (t3 - t2);
  const Eigen::Vector3d b1 = ((t2 - t) * a1 + (t - t0) * a2) / (t2 - t0);
  const Eigen::Vector3d b2 = ((t3 - t) * a2 + (t - t1) * a3) / (t3 - t1);
  return ((t2 - t) * b1 + (t - t1) * b2) / (t2 - t1);
}

std::vector<Eigen::Vector3d> dedupe(const std::vector<Eigen::Vector3d>& points, double tolerance,
                                    std::vector<int>* kept) {
  std::vector<Eigen::Vector3d> out;
  if (kept) kept->clear();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!out.empty() && (points[i] - out.back()).norm() <= tolerance) continue;
    out.push_back(points[i]);
    if (kept) kept->push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<SplinePoint> sampleCatmullRom(const std::vector<Eigen::Vector3d>& points, double step,
                                          double alpha, std::vector<int>* kept, int subdivisions) {
  std::vector<SplinePoint> out;
  const std::vector<Eigen::Vector3d> p = dedupe(points, 0.0, kept);
  if (p.empty()) return out;
  if (p.size() == 1) {
    out.push_back({p[0], 0, 0.0});
    return out;
  }
  const int segments = static_cast<int>(p.size()) - 1;
  // Control point i (phantoms reflected at the ends: -1 and n).
  auto ctrl = [&](int i) -> Eigen::Vector3d {
    if (i < 0) return 2.0 * p[0] - p[1];
    if (i > segments) return 2.0 * p[segments] - p[segments - 1];
    return p[static_cast<std::size_t>(i)];
  };
  auto eval = [&](int s, double u) {
    if (u <= 0.0) return p[static_cast<std::size_t>(s)];
    if (u >= 1.0) return p[static_cast<std::size_t>(s) + 1];
    return catmullRomPoint(ctrl(s - 1), ctrl(s), ctrl(s + 1), ctrl(s + 2), alpha, u);
  };
  subdivisions = std::max(1, subdivisions);
  // Dense polyline: cumulative arc length at u = j / subdivisions of every segment.
  std::vector<double> s_dense;
  s_dense.reserve(static_cast<std::size_t>(segments * subdivisions + 1));
  s_dense.push_back(0.0);
  Eigen::Vector3d prev = p[0];
  for (int s = 0; s < segments; ++s) {
    for (int j = 1; j <= subdivisions; ++j) {
      const Eigen::Vector3d q = eval(s, static_cast<double>(j) / subdivisions);
      s_dense.push_back(s_dense.back() + (q - prev).norm());
      prev = q;
    }
  }
  const double length = s_dense.back();
  const double h = step > 0 ? step : length;
  const auto count = static_cast<std::size_t>(std::floor(length / h * (1 - 1e-12)));
  out.reserve(count + 2);
  std::size_t d = 0;
  for (std::size_t k = 0; k <= count; ++k) {
    const double target = static_cast<double>(k) * h;
    if (k > 0 && target >= length - 1e-3 * h) break;  // the end point follows
    while (d + 1 < s_dense.size() - 1 && s_dense[d + 1] < target) ++d;
    const double span = s_dense[d + 1] - s_dense[d];
    const double frac = span > 0 ? std::clamp((target - s_dense[d]) / span, 0.0, 1.0) : 0.0;
    const int seg = static_cast<int>(d) / subdivisions;
    const double u =
        (static_cast<double>(d % static_cast<std::size_t>(subdivisions)) + frac) / subdivisions;
    out.push_back({eval(seg, u), seg, u});
  }
  out.push_back({p.back(), segments - 1, 1.0});
  return out;
}

}  // namespace ctr::planner
