#include "ctr/session/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ctr::session {
namespace {
double dist(const Vec3& a, const Vec3& b) {
  const double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return std::sqrt(x * x + y * y + z * z);
}
}  // namespace

double interquartileMean(std::vector<double>& v) {
  const std::size_t n = v.size();
  if (n == 0) return 0;
  std::sort(v.begin(), v.end());
  // The middle half of the sample as a measure: [n/4, 3n/4) with fractional end weights.
  const double lo = 0.25 * static_cast<double>(n), hi = 0.75 * static_cast<double>(n);
  double sum = 0, w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = std::max(lo, static_cast<double>(i));
    const double b = std::min(hi, static_cast<double>(i + 1));
    if (b <= a) continue;
    sum += (b - a) * v[i];
    w += b - a;
  }
  return w > 0 ? sum / w : v[n / 2];
}

SessionMetrics computeMetrics(const SessionLog& log) {
  SessionMetrics m;
  const auto& rs = log.records;
  m.ticks = static_cast<long>(rs.size());
  const auto t = log.header.find("targets");
  m.targets = t == log.header.end() ? 0 : std::atoi(t->second.c_str());
  if (rs.empty()) return m;
  double dt = 0;
  const auto d = log.header.find("dt_s");
  if (d != log.header.end()) dt = std::atof(d->second.c_str());
  if (!(dt > 0)) dt = rs.size() > 1 ? (rs.back().t_s - rs.front().t_s) / (rs.size() - 1) : 1e-3;
  m.duration_s = rs.back().t_s - rs.front().t_s + dt;
  std::vector<double> ik_err;
  ik_err.reserve(rs.size());
  double err_int = 0;
  std::uint64_t improvements = 0;
  double t_first = -1, t_last = -1;
  for (std::size_t k = 0; k < rs.size(); ++k) {
    const SessionRecord& r = rs[k];
    const double h = k + 1 < rs.size() ? rs[k + 1].t_s - r.t_s : dt;  // this tick's duration
    if (k > 0) {
      m.tip_travel_m += dist(r.robot_tip_W, rs[k - 1].robot_tip_W);
      m.setpoint_travel_m += dist(r.p_W, rs[k - 1].p_W);
      if (r.ik_improvements > rs[k - 1].ik_improvements) {
        improvements += r.ik_improvements - rs[k - 1].ik_improvements;
        if (t_first < 0) t_first = r.t_s;
        t_last = r.t_s;
      }
    }
    err_int += dist(r.robot_tip_W, r.p_W) * h;
    if (r.sp_in_workspace) ik_err.push_back(dist(r.ik_tip_W, r.p_W));
  }
  m.error_integral_m_min = err_int / 60.0;
  m.workspace_ticks = static_cast<long>(ik_err.size());
  m.dp_ik_mm = interquartileMean(ik_err) * 1e3;
  // Between the first and the last improvement there are (improvements - 1) intervals (the
  // first counted improvement opens the first interval).
  m.dt_opt_ms =
      improvements > 1 ? (t_last - t_first) / static_cast<double>(improvements - 1) * 1e3 : 0.0;
  for (const Event& e : log.events) {
    if (e.kind == EventKind::kTargetReached) ++m.targets_reached;
  }
  m.time_per_target_s = m.targets_reached > 0 ? m.duration_s / m.targets_reached : 0.0;
  return m;
}

std::string metricsJson(const SessionMetrics& m, const std::string& in) {
  char b[1024];
  std::snprintf(
      b, sizeof b,
      "%s\"duration_s\": %.6f,\n%s\"tip_travel_m\": %.9f,\n%s\"setpoint_travel_m\": %.9f,\n"
      "%s\"error_integral_m_min\": %.9g,\n%s\"dp_ik_mm\": %.6f,\n%s\"dt_opt_ms\": %.6f,\n"
      "%s\"targets\": %d,\n%s\"targets_reached\": %d,\n%s\"time_per_target_s\": %.6f,\n"
      "%s\"ticks\": %ld,\n%s\"workspace_ticks\": %ld",
      in.c_str(), m.duration_s, in.c_str(), m.tip_travel_m, in.c_str(), m.setpoint_travel_m,
      in.c_str(), m.error_integral_m_min, in.c_str(), m.dp_ik_mm, in.c_str(), m.dt_opt_ms,
      in.c_str(), m.targets, in.c_str(), m.targets_reached, in.c_str(), m.time_per_target_s,
      in.c_str(), m.ticks, in.c_str(), m.workspace_ticks);
  return b;
}

}  // namespace ctr::session
