// The builder's progress line and end-of-build summary (text for the command to print).
#include "ctr/roadmap/builder.h"

#include <cstdio>
#include <sstream>
#include <string>

#include "ctr/roadmap/goal.h"

namespace ctr::roadmap {

namespace {
std::string duration(double s) {
  char buf[64];
  if (s < 0) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(s / 60) % 60);
  }
  return buf;
}
}  // namespace

std::string formatProgress(const Progress& p) {
  const double frac =
      p.target ? static_cast<double>(p.accepted) / static_cast<double>(p.target) : 1;
  const int width = 20;
  const int fill = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(width, '.');
  char buf[256];
  const double acc =
      p.evaluated ? 100.0 * static_cast<double>(p.accepted) / static_cast<double>(p.evaluated) : 0;
  std::snprintf(
      buf, sizeof buf, "gamma %.2f (%u/%u) [%s] %llu/%llu  %.1fk samples/s  accept %.3f%%  ETA %s",
      p.gamma, p.stage + 1, p.num_stages, bar.c_str(), static_cast<unsigned long long>(p.accepted),
      static_cast<unsigned long long>(p.target), p.samples_per_s / 1e3, acc,
      duration(p.eta_s).c_str());
  return buf;
}

std::string formatSummary(const std::vector<StageStats>& stats) {
  std::ostringstream os;
  os << "gamma_phi   accepted /   target    evaluated   acceptance   time[s]   cpu[s]   "
        "samples/core-s\n";
  char buf[256];
  for (const auto& s : stats) {
    // The goal-biased stage's evaluations are its walk and cluster steps.
    if (isGoalStage(s)) {
      os << "     goal";
    } else {
      std::snprintf(buf, sizeof buf, "%9.2f", s.gamma);
      os << buf;
    }
    std::snprintf(buf, sizeof buf, " %10llu / %8llu %12llu %11.3f%% %9.1f %8.1f %12.0f\n",
                  static_cast<unsigned long long>(s.accepted),
                  static_cast<unsigned long long>(s.target),
                  static_cast<unsigned long long>(s.evaluated), 100.0 * s.acceptance(), s.wall_s,
                  s.cpu_s, s.cpu_s > 0 ? static_cast<double>(s.evaluated) / s.cpu_s : 0.0);
    os << buf;
  }
  return os.str();
}

}  // namespace ctr::roadmap
