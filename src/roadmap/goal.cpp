#include "ctr/roadmap/goal.h"

#include <ctime>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <xxhash.h>

namespace ctr::roadmap {
namespace {

// Walk and cluster steps (docs/roadmap.md, "Goal-biased stage"). A walk step moves every phi by
// N(0, sigma_phi s) and every tip angle by N(0, sigma_alpha s), s = clamp(distance / 5 mm,
// 1/20, 1) times an adaptive factor: about 1 mm of tip per step far away, finer near the goal.
constexpr double kSigmaPhi = 1e-3;       // [m]
constexpr double kSigmaAlpha = 0.05;     // [rad]
constexpr double kScaleDistance = 5e-3;  // [m]
// A walk configuration becomes a vertex when its tip has moved kChainTip from the last one kept
// or a joint has moved kChainPhi / kChainAlpha: well inside the edge box of (8) (f_ee <= 4 mm,
// |dphi| < 5 mm, |dalpha^B| < 40 deg), so that consecutive chain vertices can be joined.
constexpr double kChainTip = 1e-3;                  // [m]
constexpr double kChainPhi = 2.5e-3;                // [m]
constexpr double kChainAlpha = 20.0 * kPi / 180.0;  // [rad]
// A step that moves the tip or a joint further than this from the current configuration counts
// as a failure (the step shrinks): with the spacing above, a link is then at most 2.5 mm of tip,
// 4.5 mm of phi and 35 deg of alpha^B, inside (8)'s box (tests:
// GoalStage.LinksFormAForestAndMeetTheEdgeRule).
constexpr double kStepTip = 1.5e-3;                // [m]
constexpr double kStepPhi = 2e-3;                  // [m]
constexpr double kStepAlpha = 15.0 * kPi / 180.0;  // [rad]
// A walk's end is kept as a vertex only this far (tip) from the last kept one: clear of (8)'s
// eps_min = 0.2 mm.
constexpr double kSettleTip = 0.3e-3;  // [m]
// Cluster samples around a configuration within the radius.
constexpr double kClusterPhi = 0.3e-3;   // [m]
constexpr double kClusterAlpha = 0.015;  // [rad]
constexpr int kSeeds = 4;                // nearest earlier vertices a target's walks start from
constexpr int kFailuresToShrink = 20;    // consecutive rejected steps before halving the step
constexpr double kMinFactor = 1.0 / 16;

using Clock = std::chrono::steady_clock;

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

/// Standard normal number from two 32-bit draws (Box-Muller; portable, unlike
/// std::normal_distribution).
double gaussian(std::mt19937& engine) {
  const double u1 = unitFromBits(static_cast<std::uint32_t>(engine()));
  const double u2 = unitFromBits(static_cast<std::uint32_t>(engine()));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
}

double tipDistance(const VertexRecord& v, const std::array<double, 3>& t) {
  const double dx = v.tip[0] - t[0], dy = v.tip[1] - t[1], dz = v.tip[2] - t[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

struct TargetRun {
  std::vector<VertexRecord> vertices;
  std::vector<VertexLink> links;
  GoalTargetOutcome outcome;
};

/// A vertex and its index in the roadmap (earlier stages first, then the goal stage's).
struct Indexed {
  VertexRecord v;
  std::uint32_t index = 0;
};

class TargetWalker {
 public:
  /// `first_index`: the roadmap index this target's first kept vertex gets.
  TargetWalker(const SamplingProblem& problem, const GoalSpec& goal, SampleEvaluator& evaluator,
               std::mt19937& engine, const std::array<double, 3>& target, std::uint32_t stage,
               std::uint64_t cap, std::uint32_t first_index, const std::atomic<bool>* stop)
      : p_(problem),
        g_(goal),
        ev_(evaluator),
        eng_(engine),
        t_(target),
        stage_(stage),
        cap_(cap),
        first_(first_index),
        stop_(stop) {}

  /// Walks from `leading` (in order: the previous target's end, the start), then from the
  /// nearest earlier vertices, until one ends within the radius; then samples around. Returns
  /// where the walks got nearest (a leading seed for the next target).
  Indexed run(const VertexSet& prior, const std::vector<Indexed>& leading, TargetRun& out) {
    GoalTargetOutcome& o = out.outcome;
    // Nearest earlier vertices (ties by index: deterministic) and those within the radius.
    std::vector<std::pair<double, std::size_t>> d(prior.size());
    std::vector<Indexed> pool;  // configurations within the radius
    for (std::size_t i = 0; i < prior.size(); ++i) {
      const double dx = prior.tip[3 * i] - t_[0], dy = prior.tip[3 * i + 1] - t_[1],
                   dz = prior.tip[3 * i + 2] - t_[2];
      d[i] = {std::sqrt(dx * dx + dy * dy + dz * dz), i};
    }
    const std::size_t k = std::min<std::size_t>(kSeeds, d.size());
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    for (const auto& [dist, i] : d) {
      if (dist < g_.radius) {
        pool.push_back(priorVertex(prior, i));
        ++o.near_before;
      }
    }
    o.start_distance = k ? d[0].first : 1e9;
    for (const auto& l : leading) {
      o.start_distance = std::min(o.start_distance, tipDistance(l.v, t_));
    }
    o.best_distance = o.start_distance;
    Indexed end = k ? priorVertex(prior, d[0].second) : leading.empty() ? Indexed{} : leading[0];
    double end_distance = tipDistance(end.v, t_);
    if (k + leading.size() == 0) return end;
    const bool covered = o.near_before >= g_.per_target;
    // Walks, leading seeds first, then the nearest earlier vertices, until one ends within the
    // radius. A covered target still gets the walk from the leading seed (it joins the chain).
    std::vector<Indexed> seeds = leading;
    for (std::size_t s = 0; s < k && !covered; ++s)
      seeds.push_back(priorVertex(prior, d[s].second));
    bool reached = false;
    for (std::size_t s = 0; s < seeds.size() && !reached && budgetLeft(out); ++s) {
      const Indexed e = walk(seeds[s], out, pool, reached);
      const double de = tipDistance(e.v, t_);
      if (reached || de < end_distance) {
        end = e;
        end_distance = de;
      }
      if (covered) break;
    }
    if (covered) return end;
    // Samples around the configurations within the radius, each linked to its base.
    std::uint32_t misses = 0;
    while (!pool.empty() && o.near_before + o.near_added < g_.per_target && budgetLeft(out) &&
           misses < 50 * g_.per_target) {
      const Indexed base = pool[eng_() % pool.size()];
      VertexRecord c = perturb(base.v, kClusterPhi, kClusterAlpha);
      // Kept only when its link to the base can be an edge: the tips clear of eps_min, and no
      // joint further than a walk step (near instability a small change of alpha^T can turn
      // alpha^B by more than (8)'s 40 deg).
      if (accept(c, out) && tipDistance(c, t_) < g_.radius && tipApart(c, base.v, kSettleTip) &&
          !stepTooLong(c, base.v)) {
        pool.push_back(keep(c, out, true, base.index));
        misses = 0;
      } else {
        ++misses;
      }
    }
    return end;
  }

 private:
  bool stopped() const { return stop_ && stop_->load(std::memory_order_relaxed); }
  bool budgetLeft(const TargetRun& out) const {
    return out.vertices.size() < cap_ && out.outcome.evaluated < g_.evaluations && !stopped();
  }

  VertexRecord perturb(const VertexRecord& from, double sigma_phi, double sigma_alpha) {
    VertexRecord c = from;
    for (int k = 0; k < p_.dims.num_sections; ++k) {
      const double v = from.phi[k] + sigma_phi * gaussian(eng_);
      c.phi[k] = std::clamp(v, 0.0, p_.phi_max[static_cast<std::size_t>(k)]);
    }
    for (int i = 0; i < p_.dims.num_tubes; ++i) {
      c.alpha_tip[i] = wrapAngle(from.alpha_tip[i] + sigma_alpha * gaussian(eng_));
    }
    return c;
  }

  bool accept(VertexRecord& c, TargetRun& out) {
    ++out.outcome.evaluated;
    c.stage = static_cast<std::uint8_t>(stage_);
    return ev_.evaluate(c.phi.data(), c.alpha_tip.data(), g_.thresholds, c);
  }

  static Indexed priorVertex(const VertexSet& prior, std::size_t i) {
    return {prior.record(i), static_cast<std::uint32_t>(i)};
  }

  /// Keeps c as a vertex linked to vertex `from`; returns it with its roadmap index.
  Indexed keep(const VertexRecord& c, TargetRun& out, bool near, std::uint32_t from) {
    const auto index = first_ + static_cast<std::uint32_t>(out.vertices.size());
    out.vertices.push_back(c);
    out.links.push_back({from, index});
    if (near) {
      ++out.outcome.near_added;
    } else {
      ++out.outcome.walk_added;
    }
    out.outcome.best_distance = std::min(out.outcome.best_distance, tipDistance(c, t_));
    return {c, index};
  }

  static bool tipApart(const VertexRecord& a, const VertexRecord& b, double d) {
    double tip2 = 0;
    for (int k = 0; k < 3; ++k) tip2 += (a.tip[k] - b.tip[k]) * (a.tip[k] - b.tip[k]);
    return tip2 >= d * d;
  }

  /// Whether c has moved at least (tip, phi, alpha) from `from` in the tip or in any joint.
  bool movedFrom(const VertexRecord& c, const VertexRecord& from, double tip, double phi,
                 double alpha) const {
    double tip2 = 0;
    for (int k = 0; k < 3; ++k) tip2 += (c.tip[k] - from.tip[k]) * (c.tip[k] - from.tip[k]);
    if (tip2 >= tip * tip) return true;
    for (int k = 0; k < p_.dims.num_sections; ++k) {
      if (std::abs(c.phi[k] - from.phi[k]) >= phi) return true;
    }
    for (int i = 0; i < p_.dims.num_tubes; ++i) {
      if (std::abs(wrapAngle(c.alpha_base[i] - from.alpha_base[i])) >= alpha) return true;
    }
    return false;
  }
  bool farFromLastKept(const VertexRecord& c, const VertexRecord& last) const {
    return movedFrom(c, last, kChainTip, kChainPhi, kChainAlpha);
  }
  bool stepTooLong(const VertexRecord& c, const VertexRecord& cur) const {
    return movedFrom(c, cur, kStepTip, kStepPhi, kStepAlpha);
  }

  /// Greedy walk from `seed` (an accepted vertex): a step is kept when (7) accepts it and the
  /// tip gets closer. Ends within the radius (the configuration joins the pool), when the step
  /// has shrunk to its least and still fails, or when the target's budget is spent. Every kept
  /// vertex is linked to the one kept before it (the seed for the first).
  Indexed walk(const Indexed& seed, TargetRun& out, std::vector<Indexed>& pool, bool& reached) {
    VertexRecord cur = seed.v;
    Indexed last = seed;
    double dist = tipDistance(cur, t_);
    double factor = 1.0;
    int failures = 0;
    while (budgetLeft(out)) {
      const double s = std::clamp(dist / kScaleDistance, 1.0 / 20, 1.0) * factor;
      VertexRecord c = perturb(cur, kSigmaPhi * s, kSigmaAlpha * s);
      const bool ok = accept(c, out) && !stepTooLong(c, cur);
      const double dc = ok ? tipDistance(c, t_) : dist;
      if (!ok || !(dc < dist)) {
        if (++failures >= kFailuresToShrink) {
          if (factor <= kMinFactor) return settle(cur, last, out);  // stuck: unsafe or farther
          factor *= 0.5;
          failures = 0;
        }
        continue;
      }
      failures = 0;
      factor = std::min(1.0, factor * 1.5);
      cur = c;
      dist = dc;
      // Within the radius and clear of eps_min from the last vertex (else the link could not
      // be an edge: walk on, the next steps get nearer the target and further from it).
      if (dist < g_.radius && tipApart(cur, last.v, kSettleTip)) {
        const Indexed kept = keep(cur, out, true, last.index);
        pool.push_back(kept);
        reached = true;
        return kept;
      }
      if (farFromLastKept(cur, last.v)) last = keep(cur, out, false, last.index);
    }
    return settle(cur, last, out);
  }

  /// Where a walk that did not reach the radius ends, as a vertex (the next walk's seed must be
  /// one, so that the chain stays joined): cur kept when its tip is clear of eps_min from the
  /// last kept vertex (else the two could not share an edge) and the budget allows, else last.
  Indexed settle(const VertexRecord& cur, const Indexed& last, TargetRun& out) {
    if (!tipApart(cur, last.v, kSettleTip) || out.vertices.size() >= cap_) return last;
    return keep(cur, out, false, last.index);
  }

  const SamplingProblem& p_;
  const GoalSpec& g_;
  SampleEvaluator& ev_;
  std::mt19937& eng_;
  std::array<double, 3> t_;
  std::uint32_t stage_;
  std::uint64_t cap_;
  std::uint32_t first_;
  const std::atomic<bool>* stop_;
};

}  // namespace

bool hasStart(const SamplingProblem& problem) {
  return static_cast<int>(problem.start_phi.size()) == problem.dims.num_sections &&
         static_cast<int>(problem.start_alpha_tip.size()) == problem.dims.num_tubes;
}

bool hasGoalStage(const SamplingProblem& problem, const GoalSpec& goal) {
  return goal.budget > 0 && !problem.targets_B.empty();
}

StageStats goalStageSpec(const GoalSpec& goal) {
  StageStats s;
  s.gamma = 0;
  s.thresholds = goal.thresholds;
  s.target = goal.budget;
  return s;
}

std::uint64_t goalHash(const SamplingProblem& problem, const GoalSpec& goal) {
  if (!hasGoalStage(problem, goal)) return 0;
  std::ostringstream os;
  os.precision(17);
  // "links": the walks' links are edges (a roadmap built before them is rebuilt).
  os << "goal links " << goal.budget << ' ' << goal.per_target << ' ' << goal.radius << ' '
     << goal.evaluations;
  for (const auto& t : problem.targets_B) os << ' ' << t[0] << ' ' << t[1] << ' ' << t[2];
  os << " start";
  for (double v : problem.start_phi) os << ' ' << v;
  for (double v : problem.start_alpha_tip) os << ' ' << v;
  const std::string s = os.str();
  const std::uint64_t h = XXH3_64bits(s.data(), s.size());
  return h ? h : 1;
}

GoalStageResult sampleGoalStage(const SamplingProblem& problem, const GoalSpec& goal,
                                const RandomParams& random, std::uint32_t stage,
                                const VertexSet& prior, const std::atomic<bool>* stop) {
  GoalStageResult res;
  res.stats = goalStageSpec(goal);
  if (!hasGoalStage(problem, goal)) {
    res.stats.target = 0;
    return res;
  }
  const auto t0 = Clock::now();
  const double c0 = threadCpuSeconds();
  const std::size_t nt = problem.targets_B.size();
  auto evaluator = problem.make_evaluator();
  // The start configuration, when (7) accepts it, is the stage's first vertex and the first
  // target's leading seed: the chain of walks start -> target 1 -> target 2 ... joins the start
  // to every target a walk reaches, and consecutive targets to each other.
  std::vector<Indexed> leading;
  const bool with_start = hasStart(problem);
  const std::uint64_t cap = (goal.budget - (with_start ? 1 : 0)) / nt;
  const auto first = static_cast<std::uint32_t>(prior.size());
  if (with_start) {
    VertexRecord v;
    for (int k = 0; k < problem.dims.num_sections; ++k) v.phi[k] = problem.start_phi[k];
    for (int i = 0; i < problem.dims.num_tubes; ++i) v.alpha_tip[i] = problem.start_alpha_tip[i];
    v.stage = static_cast<std::uint8_t>(stage);
    ++res.stats.evaluated;
    if (evaluator->evaluate(v.phi.data(), v.alpha_tip.data(), goal.thresholds, v)) {
      res.vertices.push_back(v);
      leading.push_back({v, first});
    }
  }
  const std::vector<Indexed> start = leading;
  for (std::size_t t = 0; t < nt; ++t) {
    std::mt19937 engine = blockEngine(random, stage, t);
    const auto next = first + static_cast<std::uint32_t>(res.vertices.size());
    TargetWalker w(problem, goal, *evaluator, engine, problem.targets_B[t], stage, cap, next, stop);
    TargetRun run;
    const Indexed end = w.run(prior, leading, run);
    if (stop && stop->load()) {
      res.complete = false;
      return res;
    }
    res.stats.evaluated += run.outcome.evaluated;
    res.targets.push_back(run.outcome);
    res.vertices.insert(res.vertices.end(), run.vertices.begin(), run.vertices.end());
    res.links.insert(res.links.end(), run.links.begin(), run.links.end());
    // The next target's walks: from where this one got nearest, then from the start.
    leading.clear();
    if (!start.empty() || !run.vertices.empty() || prior.size() > 0) leading.push_back(end);
    if (!start.empty()) leading.push_back(start[0]);
  }
  res.stats.accepted = res.vertices.size();
  res.stats.cpu_s = threadCpuSeconds() - c0;
  res.stats.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

}  // namespace ctr::roadmap
