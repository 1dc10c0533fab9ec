#include "ctr/study/legs.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "ctr/core/worker_error.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/session/engine.h"
#include "ctr/study/study.h"

namespace ctr::study {
namespace {

/// The configuration [phi, alpha^T] of the roadmap vertex whose tip is nearest p_W, and that
/// tip's distance from p_W (brute force: a few ms per target on a 1M roadmap).
Eigen::VectorXd nearestVertexConfiguration(const session::SessionSetup& s,
                                           const Eigen::Vector3d& p_W, double& distance) {
  const roadmap::Roadmap& rm = *s.roadmap;
  const Eigen::Vector3d p_B = s.scene.X_WB.inverse() * p_W;
  std::size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < rm.numVertices(); ++i) {
    const double d2 = (rm.tip(i) - p_B).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  distance = std::sqrt(best_d2);
  const int ns = rm.dims().num_sections, nt = rm.dims().num_tubes;
  Eigen::VectorXd q(ns + nt);
  q.head(ns) = rm.phi(best);
  q.tail(nt) = rm.alphaTip(best);
  return q;
}

/// One leg session: the base's models with one target, from q_start, the operator of `mode`.
session::RunResult runLeg(const session::SessionSetup& base, const LegOptions& o,
                          session::Mode mode, const Eigen::VectorXd& q_start,
                          const Eigen::Vector3d& target_W) {
  session::SessionSetup s =
      session::buildSetup(operatorSession(base.config, mode, o.seed, o.op, o.seconds), base);
  s.models.targets_W = {target_W};
  s.q_start = q_start;
  return session::runDeterministic(s, "");  // no log: its header would name the whole task
}

}  // namespace

double blockedFraction(const anatomy::Anatomy& a, const Eigen::Vector3d& a_W,
                       const Eigen::Vector3d& b_W, double clearance, double step) {
  const double length = (b_W - a_W).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  int blocked = 0;
  // Midpoints of n equal pieces: each stands for 1/n of the segment.
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d p = a_W + (b_W - a_W) * ((k + 0.5) / n);
    if (a.signedDistance(p) < clearance) ++blocked;
  }
  return static_cast<double>(blocked) / n;
}

std::vector<LegResult> analyseLegs(const session::SessionSetup& base, const LegOptions& o) {
  if (!base.roadmap) {
    throw session::SessionConfigError("--legs needs --roadmap FILE (guided legs plan on it)");
  }
  if (!(o.seconds > 0)) throw session::SessionConfigError("leg time limit must be > 0");
  const auto& targets = base.models.targets_W;
  const double clearance = base.scene.thresholds.d_col + base.scene.robot->tube(0).outer_radius;
  std::vector<LegResult> legs(targets.size());
  std::vector<Eigen::VectorXd> starts(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    LegResult& l = legs[i];
    l.index = static_cast<int>(i) + 1;
    l.from = static_cast<int>(i);
    if (i == 0) {
      starts[i] = base.q_start;
    } else {
      starts[i] = nearestVertexConfiguration(base, targets[i - 1], l.start_offset_m);
    }
    // The start configuration's tip, through the engine's own robot.
    const session::SessionEngine probe(base.models, starts[i], base.options, nullptr);
    const Eigen::Vector3d from_W = probe.robotTipW();
    l.straight_m = (targets[i] - from_W).norm();
    l.outside_fraction =
        blockedFraction(*base.scene.anatomy, from_W, targets[i], clearance, o.step);
  }
  // The sessions: free and guided per leg, `jobs` at once (each its own setup and engine).
  const int total = 2 * static_cast<int>(targets.size());
  std::atomic<int> next{0};
  core::WorkerError error;
  auto work = [&] {
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= total || error.failed()) return;
      const std::size_t i = static_cast<std::size_t>(k / 2);
      const bool guided = k % 2 == 1;
      const session::RunResult r = runLeg(
          base, o, guided ? session::Mode::kGuided : session::Mode::kFree, starts[i], targets[i]);
      LegResult& l = legs[i];
      if (guided) {
        l.guided_reached = r.targets_reached == 1;
        l.guided_s = r.duration_s;
        l.path_m = r.first_path_m;
      } else {
        l.free_reached = r.targets_reached == 1;
        l.free_s = r.duration_s;
      }
    }
  };
  core::runOnThreads(std::max(1, std::min(o.jobs, total)), error, work);
  return legs;
}

}  // namespace ctr::study
