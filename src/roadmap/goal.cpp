#include "ctr/roadmap/goal.h"

#include <ctime>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <xxhash.h>

#include "goal_explore.h"
#include "goal_steps.h"

namespace ctr::roadmap {
namespace {

using namespace goal_steps;  // the step rules (goal_steps.h)

// Cluster samples around a configuration within the radius.
constexpr double kClusterPhi = 0.3e-3;   // [m]
constexpr double kClusterAlpha = 0.015;  // [rad]
constexpr int kSeeds = 4;                // nearest earlier vertices a target's walks start from
constexpr double kClMargin = 0.9;        // a bridge link's h_cl below 0.9 eps_cl (rounding)

using Clock = std::chrono::steady_clock;

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct TargetRun {
  std::vector<VertexRecord> vertices;
  std::vector<VertexLink> links;
  GoalTargetOutcome outcome;
};

/// A vertex and its index in the roadmap (earlier stages first, then the goal stage's).
using Indexed = Root;

/// h_cl of (8) between two configurations (docs/roadmap.md: RMS over the centre lines
/// resampled every `step` from the base plane, the shorter repeating its tip), in double
/// precision (the local planner's int16 quantisation differs by < 5 um).
double linkRms(SampleEvaluator& ev, double step, const VertexRecord& a, const VertexRecord& b,
               std::vector<Eigen::Vector3d>& cl_a, std::vector<Eigen::Vector3d>& cl_b) {
  ev.centreline(a.phi.data(), a.alpha_tip.data(), step, cl_a);
  ev.centreline(b.phi.data(), b.alpha_tip.data(), step, cl_b);
  const std::size_t n = std::max(cl_a.size(), cl_b.size());
  if (cl_a.empty() || cl_b.empty()) return 0.0;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += (cl_a[std::min(i, cl_a.size() - 1)] - cl_b[std::min(i, cl_b.size() - 1)]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(n));
}

/// Union-find over roadmap indices, joined by links (path halving, union by index: the lower
/// index is the representative, so the result does not depend on the order of joins).
class Links {
 public:
  explicit Links(std::size_t n) : parent_(n) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::uint32_t>(i);
  }
  std::uint32_t find(std::uint32_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

class TargetWalker {
 public:
  /// `first_index`: the roadmap index this target's first kept vertex gets.
  TargetWalker(const SamplingProblem& problem, const GoalSpec& goal, SampleEvaluator& evaluator,
               std::mt19937& engine, const std::array<double, 3>& target, std::uint32_t stage,
               std::uint64_t cap, std::uint64_t spare, std::uint64_t& bridge_pool, Links& joined,
               bool has_start, std::uint32_t start_index, std::uint32_t first_index,
               const std::atomic<bool>* stop)
      : p_(problem),
        rules_(problem),
        g_(goal),
        ev_(evaluator),
        eng_(engine),
        t_(target),
        stage_(stage),
        cap_(cap),
        spare_(spare),
        bridge_pool_(bridge_pool),
        joined_(joined),
        has_start_(has_start),
        start_index_(start_index),
        first_(first_index),
        stop_(stop) {}

  /// Walks from `leading` (in order: the previous target's end, the start), then from the
  /// nearest earlier vertices, until one ends within the radius; when no walk from the start's
  /// chain got there, the exploration (goal_explore.h) from `rooted` (the configurations of
  /// earlier targets and stages joined to the start by links); then samples around. Returns
  /// where the walks got nearest (a leading seed for the next target).
  Indexed run(const VertexSet& prior, const std::vector<Indexed>& leading,
              const std::vector<Indexed>& rooted, TargetRun& out) {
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
    // Walks, leading seeds first, until one ends within the radius. A covered target still
    // gets the walk from the leading seed (it joins the chain).
    bool reached = false;
    const auto walkFrom = [&](const Indexed& seed) {
      const Indexed e = walk(seed, out, pool, reached);
      const double de = tipDistance(e.v, t_);
      if (reached || de < end_distance) {
        end = e;
        end_distance = de;
      }
    };
    for (std::size_t s = 0; s < leading.size() && !reached && budgetLeft(out); ++s) {
      walkFrom(leading[s]);
      if (covered) break;
    }
    const bool from_start = reached;
    // Then from the nearest earlier vertices (coverage, perhaps in another component).
    for (std::size_t s = 0; s < k && !covered && !reached && budgetLeft(out); ++s) {
      walkFrom(priorVertex(prior, d[s].second));
    }
    // The target's configurations are not joined to the start (no walk from its chain got
    // there): connect the two by an exploration (RRT-Connect) between the configurations
    // linked to the start and those within the radius with the chain that reached them, so
    // that the target joins the start's chain where a greedy walk cannot get round an obstacle;
    // when no walk got there at all, a goal-biased RRT from the start's side.
    if (!from_start && !rooted.empty() && g_.explore_evaluations > 0) {
      // The start's side: every vertex links join to it. The target's: the vertices linked to
      // where the walks ended (the next target's walks begin there), earlier ones within the
      // radius included.
      std::vector<Indexed> joined = rooted, side;
      const std::uint32_t end_set = joined_.find(end.index);
      for (const Indexed& c : pool)
        if (c.index < first_ && joined_.find(c.index) == end_set) side.push_back(c);
      for (std::size_t i = 0; i < out.vertices.size(); ++i) {
        const Indexed c{out.vertices[i], first_ + static_cast<std::uint32_t>(i)};
        if (joinedToStart(c.index)) {
          joined.push_back(c);
        } else if (joined_.find(c.index) == end_set) {
          side.push_back(c);
        }
      }
      Indexed e;
      if (pool.empty()) {
        if (explorer(out).reach(joined, t_, g_.radius, g_.explore_evaluations,
                                bridgeSink(out, pool, e))) {
          o.explore_reached = true;
          end = e;
          end_distance = tipDistance(e.v, t_);
        }
      } else if (!joinedToStart(end.index) && !side.empty()) {
        o.explore_reached = explorer(out).connect(joined, side, t_, g_.radius,
                                                  g_.explore_evaluations, bridgeSink(out, pool, e));
        // A new end within the radius (the goal-biased search's): the next target starts there.
        if (o.explore_reached && e.index >= first_) {
          end = e;
          end_distance = tipDistance(e.v, t_);
        }
      }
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
        pool.push_back(keep(c, out, true, base));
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
    return rules_.perturb(eng_, from, sigma_phi, sigma_alpha);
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
  Indexed keep(const VertexRecord& c, TargetRun& out, bool near, const Indexed& from) {
    const auto index = first_ + static_cast<std::uint32_t>(out.vertices.size());
    out.vertices.push_back(c);
    link(from, {c, index}, out);
    if (near) {
      ++out.outcome.near_added;
    } else {
      ++out.outcome.walk_added;
    }
    out.outcome.best_distance = std::min(out.outcome.best_distance, tipDistance(c, t_));
    return {c, index};
  }

  /// Records the link a-b; it joins the two in `joined_` when it will be an edge (h_cl is the
  /// one part of (8) the walks' step bounds do not bound).
  void link(const Indexed& a, const Indexed& b, TargetRun& out) {
    out.links.push_back({a.index, b.index});
    // Only the exploration reads which vertices links join (no centre lines spent without it).
    if (g_.explore_evaluations > 0 && centrelineRms(a.v, b.v) < g_.link_eps_cl)
      joined_.join(a.index, b.index);
  }
  bool joinedToStart(std::uint32_t i) {
    return has_start_ && joined_.find(i) == joined_.find(start_index_);
  }

  bool movedFrom(const VertexRecord& c, const VertexRecord& from, double tip, double phi,
                 double alpha) const {
    return rules_.movedFrom(c, from, tip, phi, alpha);
  }
  bool farFromLastKept(const VertexRecord& c, const VertexRecord& last) const {
    return rules_.farFromLastKept(c, last);
  }
  bool stepTooLong(const VertexRecord& c, const VertexRecord& cur) const {
    return rules_.stepTooLong(c, cur);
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
        const Indexed kept = keep(cur, out, true, last);
        pool.push_back(kept);
        reached = true;
        return kept;
      }
      if (farFromLastKept(cur, last.v)) last = keep(cur, out, false, last);
    }
    return settle(cur, last, out);
  }

  Explorer explorer(TargetRun& out) {
    return Explorer(p_, ev_, eng_, g_.thresholds, stage_, out.outcome.explored, stop_);
  }
  /// Keeps a path the exploration found as a bridge; one ending at a new vertex (`end`) adds it
  /// to the pool.
  PathSink bridgeSink(TargetRun& out, std::vector<Indexed>& pool, Indexed& end) {
    return [this, &out, &pool, &end](const std::vector<VertexRecord>& path, std::uint32_t first,
                                     std::uint32_t last) {
      if (!keepBridge(path, first, last, out, &end)) return false;
      if (last == kNewEnd) pool.push_back(end);
      return true;
    };
  }

  double centrelineRms(const VertexRecord& a, const VertexRecord& b) {
    return linkRms(ev_, p_.centreline_step, a, b, cl_a_, cl_b_);
  }

  /// Whether a link between a and b fits (8) as the walks' do: the tips 0.3-3.5 mm apart, no
  /// phi more than 4.5 mm and no alpha^B more than 35 deg.
  bool linkFits(const VertexRecord& a, const VertexRecord& b) const {
    return tipApart(a, b, kSettleTip) && !tipApart(a, b, kChainTip + kStepTip + 1e-3) &&
           !movedFrom(a, b, 1e9, kChainPhi + kStepPhi, kChainAlpha + kStepAlpha);
  }

  /// Keeps the inside of `path` (its ends: vertices `first_vertex` and `last_vertex` of the
  /// roadmap) as a chain: a vertex whenever the tip or a joint has moved the chain spacing from
  /// the last kept one, linked to it, and the last linked to `last_vertex`; if every link fits
  /// and the target's budget allows; false (nothing kept) otherwise.
  /// With last_vertex kNewEnd the path's end is kept as a new vertex (`end`), not linked to one.
  bool keepBridge(const std::vector<VertexRecord>& path, std::uint32_t first_vertex,
                  std::uint32_t last_vertex, TargetRun& out, Indexed* end = nullptr) {
    const bool new_end = last_vertex == kNewEnd;
    std::vector<std::size_t> kept{0};
    for (std::size_t j = 1; j + 1 < path.size(); ++j) {
      if (farFromLastKept(path[j], path[kept.back()])) kept.push_back(j);
    }
    // The end too close to the last kept one: link the one before to it instead.
    if (kept.size() > 1 && !tipApart(path.back(), path[kept.back()], kSettleTip)) kept.pop_back();
    kept.push_back(path.size() - 1);
    for (std::size_t j = 1; j < kept.size(); ++j) {
      if (!linkFits(path[kept[j - 1]], path[kept[j]]) ||
          !(centrelineRms(path[kept[j - 1]], path[kept[j]]) < kClMargin * g_.link_eps_cl))
        return false;
    }
    // A bridge may use what earlier targets left unkept, keeping room for the samples around
    // the target's configurations; the cap grows by what it used.
    const std::uint64_t near = out.outcome.near_before + out.outcome.near_added + (new_end ? 1 : 0);
    const std::uint64_t room = near >= g_.per_target ? 0 : g_.per_target - near;
    const std::uint64_t bridge = kept.size() - (new_end ? 1 : 2);
    const std::uint64_t need = out.vertices.size() + bridge + room;
    if (need > cap_ + spare_ + bridge_pool_) return false;
    if (need > cap_ + spare_) bridge_pool_ -= need - (cap_ + spare_);
    cap_ = std::max(cap_, need);
    out.outcome.bridge_added = static_cast<std::uint32_t>(bridge);
    Indexed last{path[0], first_vertex};
    for (std::size_t j = 1; j + 1 < kept.size(); ++j) {
      const VertexRecord& c = path[kept[j]];
      last = keep(c, out, tipDistance(c, t_) < g_.radius, last);
    }
    if (new_end) {
      const VertexRecord& c = path.back();
      last = keep(c, out, tipDistance(c, t_) < g_.radius, last);
      if (end) *end = last;
    } else {
      link(last, {path.back(), last_vertex}, out);
    }
    return true;
  }

  /// Where a walk that did not reach the radius ends, as a vertex (the next walk's seed must be
  /// one, so that the chain stays joined): cur kept when its tip is clear of eps_min from the
  /// last kept vertex (else the two could not share an edge) and the budget allows, else last.
  Indexed settle(const VertexRecord& cur, const Indexed& last, TargetRun& out) {
    if (!tipApart(cur, last.v, kSettleTip) || out.vertices.size() >= cap_) return last;
    return keep(cur, out, false, last);
  }

  const SamplingProblem& p_;
  StepRules rules_;
  const GoalSpec& g_;
  SampleEvaluator& ev_;
  std::mt19937& eng_;
  std::array<double, 3> t_;
  std::uint32_t stage_;
  std::uint64_t cap_;           ///< vertices this target may keep
  std::uint64_t spare_;         ///< vertices earlier targets left unkept (a bridge may use them)
  std::uint64_t& bridge_pool_;  ///< the stage's vertices for bridges still unused
  Links& joined_;               ///< union-find of the links that will be edges (the stage's)
  bool has_start_;
  std::uint32_t start_index_;
  std::vector<Eigen::Vector3d> cl_a_, cl_b_;  // centre-line scratch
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
  s.target = goal.budget + goal.bridge_budget;
  return s;
}

std::uint64_t goalHash(const SamplingProblem& problem, const GoalSpec& goal) {
  if (!hasGoalStage(problem, goal)) return 0;
  std::ostringstream os;
  os.precision(17);
  // "links": the walks' links are edges (a roadmap built before them is rebuilt).
  // "explore": the exploration from the start's chain (a roadmap built before it is rebuilt).
  os << "goal links " << goal.budget << ' ' << goal.per_target << ' ' << goal.radius << ' '
     << goal.evaluations;
  if (goal.explore_evaluations > 0)
    os << " explore " << goal.explore_evaluations << ' ' << goal.bridge_budget << ' '
       << goal.link_eps_cl;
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
  // The configurations joined to the start by links (the exploration's roots): a union-find
  // over the links (earlier-stage vertices included: a bridge may end at one).
  Links joined(first + goal.budget + goal.bridge_budget + 1);
  std::uint64_t bridge_pool = goal.bridge_budget, bridges_used = 0;
  std::vector<Indexed> rooted = start;
  std::vector<std::uint32_t> touched_prior;  // earlier-stage vertices some link names
  for (std::size_t t = 0; t < nt; ++t) {
    std::mt19937 engine = blockEngine(random, stage, t);
    const auto next = first + static_cast<std::uint32_t>(res.vertices.size());
    // What the earlier targets left of their caps (a bridge may use it, then the bridges'
    // share: the stage stays within budget + bridge_budget).
    const std::uint64_t allowed = cap * t + (with_start ? 1 : 0) + bridges_used;
    const std::uint64_t spare = allowed > res.vertices.size() ? allowed - res.vertices.size() : 0;
    const std::uint64_t pool_before = bridge_pool;
    TargetWalker w(problem, goal, *evaluator, engine, problem.targets_B[t], stage, cap, spare,
                   bridge_pool, joined, !start.empty(), first, next, stop);
    TargetRun run;
    const Indexed end = w.run(prior, leading, rooted, run);
    if (stop && stop->load()) {
      res.complete = false;
      return res;
    }
    bridges_used += pool_before - bridge_pool;
    res.stats.evaluated += run.outcome.evaluated + run.outcome.explored;
    res.targets.push_back(run.outcome);
    res.vertices.insert(res.vertices.end(), run.vertices.begin(), run.vertices.end());
    res.links.insert(res.links.end(), run.links.begin(), run.links.end());
    for (const VertexLink& l : run.links) {
      for (const std::uint32_t e : {l.a, l.b})
        if (e < first) touched_prior.push_back(e);
    }
    if (!start.empty()) {
      rooted.clear();
      std::sort(touched_prior.begin(), touched_prior.end());
      touched_prior.erase(std::unique(touched_prior.begin(), touched_prior.end()),
                          touched_prior.end());
      for (const std::uint32_t i : touched_prior)
        if (joined.find(i) == joined.find(first)) rooted.push_back({prior.record(i), i});
      for (std::size_t i = 0; i < res.vertices.size(); ++i) {
        const auto index = first + static_cast<std::uint32_t>(i);
        if (joined.find(index) == joined.find(first)) rooted.push_back({res.vertices[i], index});
      }
    }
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
