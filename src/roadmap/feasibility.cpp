#include "ctr/roadmap/feasibility.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <stdexcept>
#include <thread>
#include <utility>

#include "ctr/anatomy/anatomy.h"
#include "ctr/core/threads.h"
#include "ctr/core/units.h"
#include "ctr/core/worker_error.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/scene_evaluator.h"

namespace ctr::roadmap {
namespace {

/// Component labels of the roadmap and the label of its largest component.
std::uint32_t largestComponent(const Roadmap& roadmap, std::vector<std::uint32_t>& label) {
  std::uint32_t num_comp = 0;
  label = componentLabels(roadmap.numVertices(), roadmap.csrOffsets(), roadmap.csrNeighbours(),
                          &num_comp);
  std::vector<std::size_t> size(num_comp, 0);
  for (std::uint32_t l : label) ++size[l];
  return static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
}

// ---- Diagnosis of uncovered targets -------------------------------------------------------

constexpr int kMaxJ = core::kMaxJoints;
using Config = std::array<double, kMaxJ>;  // phi (sections) then alpha^T (tubes)

// The four constraint sets, in TargetDiagnosis order.
enum Set { kReach = 0, kCol = 1, kSta = 2, kSafe = 3, kNumSets = 4 };
constexpr bool needsCol(int set) { return set == kCol || set == kSafe; }
constexpr bool needsSta(int set) { return set == kSta || set == kSafe; }

constexpr std::uint32_t kDiagnosisStage = 0x44494147;  // "DIAG": its own blockEngine streams
constexpr std::uint64_t kDiagnosisBlock = 1024;
constexpr int kStarts = 8;                    // local-search starts per target and set
constexpr std::size_t kMaxStartEvals = 4096;  // stage 1b: nearest samples evaluated per target
constexpr int kNeighbourSamples = 256;        // stage 2: samples around a containing set's best
constexpr double kSigmaMax = 10, kSigmaMin = 1e-3, kGrow = 1.5;
const double kShrink = std::pow(kGrow, -0.25);  // 1/5 success rule
constexpr double kCloseEnough = 1e-6;           // [m]: a search stops this near the target

// Per-thread evaluation of one configuration: tip, d_col, d_sta (the scene evaluator's
// functions, with its discretisations). Owns its scratch; nothing allocated per call.
class Probe {
 public:
  explicit Probe(const scene::Scene& s)
      : robot_(*s.robot),
        anatomy_(*s.anatomy),
        X_WB_(s.X_WB),
        th_(s.thresholds),
        kin_(robot_, s.thresholds.arc_step_fk),
        sta_(robot_, s.thresholds.arc_step_sta),
        s_end_(robot_.numTubes()),
        tip_(robot_.numTubes()) {
    so_.arc_step = th_.arc_step_sta;
    so_.angle_step = th_.angle_step_sta;
  }

  int numSections() const { return robot_.numSections(); }
  int numTubes() const { return robot_.numTubes(); }

  // Tip-to-base pass with the shape (the tip needs it); with the Jacobian when S is wanted.
  const Eigen::Vector3d& pass(const double* q, bool jacobian) {
    const int ns = robot_.numSections(), nt = robot_.numTubes();
    for (int i = 0; i < nt; ++i) tip_[i] = q[ns + i];
    robot_.tubeEndsFromPhi(q, s_end_.data());
    kinematics::PassOptions po;
    po.arc_step = th_.arc_step_fk;
    po.jacobian = jacobian;
    po.shape = true;
    kinematics::solveTipToBase(robot_, s_end_, tip_, po, kin_);
    return kin_.p_BTip;
  }
  const Eigen::Vector3d& tipB() const { return kin_.p_BTip; }  // of the last pass
  // On the last pass: d_col >= threshold (early exit below it).
  bool colOk() const {
    return anatomy::collisionDistance(anatomy_, X_WB_, kin_, scene::collisionOptions(th_, true)) >=
           th_.d_col;
  }
  // On the last pass (made with the Jacobian): S > 0 and d_sta >= threshold.
  bool staOk() {
    if (!(kin_.S > 0)) return false;
    return kinematics::stabilityAtLeast(robot_, s_end_, tip_, th_.d_sta, so_, sta_).accepted;
  }
  // The set's constraints on q (one pass).
  bool feasible(const double* q, int set) {
    pass(q, needsSta(set));
    if (needsCol(set) && !colOk()) return false;
    if (needsSta(set) && !staOk()) return false;
    return true;
  }
  // Everything reported about q.
  void report(const double* q, NearestConfiguration& out) {
    const int ns = robot_.numSections(), nt = robot_.numTubes();
    pass(q, true);
    out.S = kin_.S;
    out.p_WTip = X_WB_ * kin_.p_BTip;
    out.d_col =
        anatomy::collisionDistance(anatomy_, X_WB_, kin_, scene::collisionOptions(th_, false));
    out.d_sta = kinematics::stabilityFast(robot_, s_end_, tip_, so_, sta_).d_sta;
    out.phi = Eigen::Map<const Eigen::VectorXd>(q, ns);
    out.alpha_tip = Eigen::Map<const Eigen::VectorXd>(q + ns, nt);
  }
  bool accepted(const NearestConfiguration& c, int set) const {
    if (needsCol(set) && !(c.d_col >= th_.d_col)) return false;
    if (needsSta(set) && !(c.S > 0 && c.d_sta >= th_.d_sta)) return false;
    return true;
  }

 private:
  const kinematics::RobotModel& robot_;
  const anatomy::Anatomy& anatomy_;
  Eigen::Isometry3d X_WB_;
  scene::Thresholds th_;
  kinematics::KinematicsData kin_;
  kinematics::StabilityData sta_;
  kinematics::StabilityOptions so_;
  Eigen::VectorXd s_end_, tip_;
};

// Runs fn(probe, i) for i in [0, count) on `threads` threads, each with its own Probe; the
// first exception is rethrown after all have stopped.
template <class F>
void parallelFor(const scene::Scene& s, std::size_t count, int threads, F fn) {
  std::atomic<std::size_t> next{0};
  core::WorkerError error;
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(count)));
  core::runOnThreads(n, error, [&] {
    Probe probe(s);
    for (std::size_t i; !error.failed() && (i = next.fetch_add(1)) < count;) fn(probe, i);
  });
}

// splitmix64: independent, portable streams for the local searches.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A standard normal from two 32-bit draws (Box-Muller; portable, unlike std::normal_distribution).
double gaussian(std::mt19937_64& engine) {
  const double u1 = unitFromBits(static_cast<std::uint32_t>(engine()));
  const double u2 = unitFromBits(static_cast<std::uint32_t>(engine()));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * core::kPi * u2);
}

struct Start {
  Config q{};
  double distance = INFINITY;
};

// The unit step of the searches per joint: 2 % of phi_max [m], 0.05 rad (~3 degrees).
Config stepScale(const SamplingProblem& problem) {
  const int ns = problem.dims.num_sections, nt = problem.dims.num_tubes;
  Config scale{};
  for (int k = 0; k < ns; ++k) scale[k] = std::max(1e-5, 0.02 * problem.phi_max[k]);
  for (int i = 0; i < nt; ++i) scale[ns + i] = 0.05;
  return scale;
}

// (1+1)-ES from `start` with at most `budget` evaluations: a Gaussian step scaled per joint,
// phi clamped to [0, phi_max]; kept only if the tip comes nearer and the set's constraints hold.
// Returns the evaluations used; `best` holds the best configuration and its distance.
std::uint64_t localSearch(Probe& probe, const SamplingProblem& problem, const Eigen::Vector3d& p_BT,
                          int set, const Start& start, double sigma, std::uint64_t budget,
                          std::mt19937_64& engine, Start& best) {
  const int ns = problem.dims.num_sections, nt = problem.dims.num_tubes, nj = ns + nt;
  const Config scale = stepScale(problem);
  Start x = start;
  std::uint64_t used = 0;
  Config y{};
  while (used < budget && sigma > kSigmaMin && x.distance > kCloseEnough) {
    for (int j = 0; j < nj; ++j) y[j] = x.q[j] + sigma * scale[j] * gaussian(engine);
    for (int k = 0; k < ns; ++k) y[k] = std::clamp(y[k], 0.0, problem.phi_max[k]);
    // Cheapest first: the tip (one pass), then the constraints only for a nearer tip. A nearer
    // tip that fails them is tried once more at half the step (the feasible side of a
    // constraint boundary is where the nearest tips of the constrained sets lie).
    bool ok = false;
    double d = INFINITY;
    for (int tries = 0; tries < 2 && !ok && used < budget; ++tries) {
      if (tries == 1) {
        for (int j = 0; j < nj; ++j) y[j] = 0.5 * (x.q[j] + y[j]);
      }
      ++used;
      d = (probe.pass(y.data(), needsSta(set)) - p_BT).norm();
      if (!(d < x.distance)) break;
      ok = (!needsCol(set) || probe.colOk()) && (!needsSta(set) || probe.staOk());
    }
    if (ok) {
      x.q = y;
      x.distance = d;
      sigma = std::min(kSigmaMax, sigma * kGrow);
    } else {
      sigma *= kShrink;
    }
  }
  if (x.distance < best.distance) best = x;
  return used;
}

// The nearest of kNeighbourSamples configurations around `centre` (Gaussian steps of 0.25 to
// 8 times the local search's unit step, geometrically) that meet the set's constraints;
// `nearest` keeps distance infinity when none does. Returns the evaluations used.
std::uint64_t neighbourStart(Probe& probe, const SamplingProblem& problem,
                             const Eigen::Vector3d& p_BT, int set, const Start& centre,
                             std::mt19937_64& engine, Start& nearest) {
  const int ns = problem.dims.num_sections, nt = problem.dims.num_tubes, nj = ns + nt;
  const Config scale = stepScale(problem);
  Config y{};
  for (int m = 0; m < kNeighbourSamples; ++m) {
    const double sigma = 0.25 * std::pow(32.0, static_cast<double>(m) / (kNeighbourSamples - 1));
    for (int j = 0; j < nj; ++j) y[j] = centre.q[j] + sigma * scale[j] * gaussian(engine);
    for (int k = 0; k < ns; ++k) y[k] = std::clamp(y[k], 0.0, problem.phi_max[k]);
    const double d = (probe.pass(y.data(), needsSta(set)) - p_BT).norm();
    if (!(d < nearest.distance)) continue;
    if ((!needsCol(set) || probe.colOk()) && (!needsSta(set) || probe.staOk())) {
      nearest.q = y;
      nearest.distance = d;
    }
  }
  return kNeighbourSamples;
}

CoverageVerdict verdictOf(const TargetDiagnosis& d, double radius) {
  auto within = [radius](const NearestConfiguration& c) { return c.found && c.distance <= radius; };
  if (!within(d.reach)) return CoverageVerdict::kOutOfReach;
  if (within(d.safe)) return CoverageVerdict::kTooFewSamples;
  const bool col = within(d.d_col), sta = within(d.d_sta);
  if (col && !sta) return CoverageVerdict::kDSta;
  if (sta && !col) return CoverageVerdict::kDCol;
  return CoverageVerdict::kDColAndDSta;
}

}  // namespace

const char* verdictText(CoverageVerdict v) {
  switch (v) {
    case CoverageVerdict::kOutOfReach:
      return "out of reach";
    case CoverageVerdict::kDCol:
      return "d_col";
    case CoverageVerdict::kDSta:
      return "d_sta";
    case CoverageVerdict::kDColAndDSta:
      return "d_col and d_sta";
    case CoverageVerdict::kTooFewSamples:
      return "safe configurations exist; the roadmap has too few samples there";
    case CoverageVerdict::kNotDiagnosed:
      break;
  }
  return "not diagnosed";
}

std::vector<TargetDiagnosis> diagnoseTargets(const scene::Scene& scene,
                                             const std::vector<Eigen::Vector3d>& targets_W,
                                             const FeasibilityOptions& o, const Roadmap* roadmap) {
  std::vector<TargetDiagnosis> out(targets_W.size());
  if (o.diagnose_samples > kMaxDiagnoseSamples) {
    throw std::invalid_argument("diagnoseTargets: diagnose_samples " +
                                std::to_string(o.diagnose_samples) + " above the limit " +
                                std::to_string(kMaxDiagnoseSamples));
  }
  if (o.diagnose_evaluations < 1) {
    throw std::invalid_argument("diagnoseTargets: diagnose_evaluations must be >= 1");
  }
  if (o.diagnose_samples == 0 || targets_W.empty()) return out;
  const SamplingProblem problem = sceneProblem(scene);
  const int ns = problem.dims.num_sections, nt = problem.dims.num_tubes, nj = ns + nt;
  const int threads = core::resolveThreads(o.threads);
  const std::size_t n = o.diagnose_samples, num_targets = targets_W.size();
  const Eigen::Isometry3d X_BW = scene.X_WB.inverse();
  std::vector<Eigen::Vector3d> p_BT;  // targets in the base frame, where tips are
  for (const auto& p : targets_W) p_BT.push_back(X_BW * p);

  // Stage 1: configurations and their tips, uniform and each gamma by turns per block.
  std::vector<double> mix = {1.0};
  for (double g : o.gammas) mix.push_back(g);
  std::vector<double> cfg(n * nj);
  std::vector<float> tip(n * 3);
  RandomParams random;
  random.seeded = true;
  random.seed = o.seed;
  const std::size_t blocks = (n + kDiagnosisBlock - 1) / kDiagnosisBlock;
  parallelFor(scene, blocks, threads, [&](Probe& probe, std::size_t b) {
    std::mt19937 engine = blockEngine(random, kDiagnosisStage, b);
    const double gamma = mix[b % mix.size()];
    const std::size_t end = std::min<std::size_t>(n, (b + 1) * kDiagnosisBlock);
    for (std::size_t i = b * kDiagnosisBlock; i < end; ++i) {
      double* q = &cfg[i * nj];
      drawSample(engine, problem, gamma, q, q + ns);
      const Eigen::Vector3d& p = probe.pass(q, false);
      for (int c = 0; c < 3; ++c) tip[i * 3 + c] = static_cast<float>(p[c]);
    }
  });

  // The roadmap's nearest vertex per target: a safe start (re-checked, not trusted).
  std::vector<std::int64_t> vertex(num_targets, -1);
  if (roadmap && roadmap->numVertices() > 0) {
    std::vector<double> best(num_targets, INFINITY);
    for (std::size_t i = 0; i < roadmap->numVertices(); ++i) {
      const Eigen::Vector3d t = roadmap->tip(i);
      for (std::size_t k = 0; k < num_targets; ++k) {
        const double d = (t - p_BT[k]).norm();
        if (d < best[k]) best[k] = d, vertex[k] = static_cast<std::int64_t>(i);
      }
    }
  }

  // Stage 1b: per target, the nearest samples in order of distance until each set has starts.
  std::vector<std::array<std::vector<Start>, kNumSets>> starts(num_targets);
  parallelFor(scene, num_targets, threads, [&](Probe& probe, std::size_t k) {
    const Eigen::Vector3f p = p_BT[k].cast<float>();
    std::vector<std::pair<float, std::uint32_t>> order(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f t(tip[i * 3], tip[i * 3 + 1], tip[i * 3 + 2]);
      order[i] = {(t - p).norm(), static_cast<std::uint32_t>(i)};
    }
    const std::size_t m = std::min(n, kMaxStartEvals);
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(m), order.end());
    auto& st = starts[k];
    auto take = [&](const double* q, double distance, int set) {
      Start s;
      std::copy(q, q + nj, s.q.begin());
      s.distance = distance;
      st[set].push_back(s);
    };
    auto full = [&](int set) { return st[set].size() >= static_cast<std::size_t>(kStarts); };
    for (std::size_t j = 0; j < m && !(full(kCol) && full(kSta) && full(kSafe)); ++j) {
      const double* q = &cfg[order[j].second * static_cast<std::size_t>(nj)];
      const double d = (probe.pass(q, true) - p_BT[k]).norm();
      ++out[k].evaluations;
      const bool col = probe.colOk();
      const bool sta = (!full(kSta) || (col && !full(kSafe))) && probe.staOk();
      if (!full(kReach)) take(q, d, kReach);
      if (col && !full(kCol)) take(q, d, kCol);
      if (sta && !full(kSta)) take(q, d, kSta);
      if (col && sta && !full(kSafe)) take(q, d, kSafe);
    }
    if (vertex[k] >= 0) {
      const auto i = static_cast<std::size_t>(vertex[k]);
      Config q{};
      for (int c = 0; c < ns; ++c) q[c] = roadmap->phi(i)[c];
      for (int c = 0; c < nt; ++c) q[ns + c] = roadmap->alphaTip(i)[c];
      ++out[k].evaluations;
      for (int set = kReach; set < kNumSets; ++set) {
        if (probe.feasible(q.data(), set)) take(q.data(), (probe.tipB() - p_BT[k]).norm(), set);
      }
    }
  });

  // Stage 2: per target and set, the local search from each start, then from the best again;
  // in three rounds (reach; d_col and d_sta; safe) so that each constrained set also starts
  // from feasible configurations sampled around the nearest tips of the sets containing it
  // (stage-1 samples near a target can all lie in a basin away from the nearest safe tips).
  std::vector<std::array<NearestConfiguration, kNumSets>> found(num_targets);
  std::vector<std::array<Start, kNumSets>> best_of(num_targets);
  std::vector<std::array<std::uint64_t, kNumSets>> used(num_targets);
  auto search = [&](Probe& probe, std::size_t k, int set) {
    std::mt19937_64 engine(mix64(o.seed ^ mix64(k * kNumSets + static_cast<std::uint64_t>(set))));
    std::vector<Start> st = starts[k][set];
    std::uint64_t spent = 0;
    // Starts around the nearest tips of the containing sets, found in the earlier rounds.
    auto around = [&](int from) {
      if (!(best_of[k][from].distance < INFINITY)) return;
      Start nearest;
      spent += neighbourStart(probe, problem, p_BT[k], set, best_of[k][from], engine, nearest);
      if (nearest.distance < INFINITY) st.push_back(nearest);
    };
    if (set == kCol || set == kSta) around(kReach);
    if (set == kSafe) around(kCol), around(kSta);
    if (st.empty()) return;
    const auto budget = static_cast<std::uint64_t>(o.diagnose_evaluations) + spent;
    const std::uint64_t share = std::max<std::uint64_t>(1, (budget - spent) / (st.size() + 1));
    Start best;
    for (const Start& s0 : st) {
      spent += localSearch(probe, problem, p_BT[k], set, s0, 1.0, std::min(share, budget - spent),
                           engine, best);
    }
    // Polish the best with what is left, from a smaller step, while it keeps improving.
    for (double before = INFINITY; spent < budget && best.distance < before;) {
      before = best.distance;
      const Start from = best;
      spent += localSearch(probe, problem, p_BT[k], set, from, 0.1, budget - spent, engine, best);
    }
    used[k][set] = spent;
    best_of[k][set] = best;
    // Report the configuration with tip angles in (-pi, pi], every value recomputed on it.
    Config q = best.q;
    for (int i = 0; i < nt; ++i) q[ns + i] = core::wrapPi(q[ns + i]);
    NearestConfiguration& c = found[k][set];
    probe.report(q.data(), c);
    if (!probe.accepted(c, set)) probe.report(best.q.data(), c);  // the wrap crossed a boundary
    c.found = probe.accepted(c, set);
    c.distance = (c.p_WTip - targets_W[k]).norm();
    if (!c.found) c.distance = INFINITY;
  };
  parallelFor(scene, num_targets, threads,
              [&](Probe& probe, std::size_t k) { search(probe, k, kReach); });
  parallelFor(scene, num_targets * 2, threads, [&](Probe& probe, std::size_t job) {
    search(probe, job / 2, job % 2 == 0 ? kCol : kSta);
  });
  parallelFor(scene, num_targets, threads,
              [&](Probe& probe, std::size_t k) { search(probe, k, kSafe); });
  for (std::size_t k = 0; k < num_targets; ++k) {
    TargetDiagnosis& d = out[k];
    d.diagnosed = true;
    d.reach = found[k][kReach];
    d.d_col = found[k][kCol];
    d.d_sta = found[k][kSta];
    d.safe = found[k][kSafe];
    // The sets nest (safe within d_col and within d_sta, each within reach): a configuration
    // found for a smaller set that is nearer is the better answer for the larger one too.
    auto keepNearer = [](NearestConfiguration& to, const NearestConfiguration& from) {
      if (from.found && from.distance < to.distance) to = from;
    };
    keepNearer(d.d_col, d.safe);
    keepNearer(d.d_sta, d.safe);
    keepNearer(d.reach, d.d_col);
    keepNearer(d.reach, d.d_sta);
    for (std::uint64_t u : used[k]) d.evaluations += u;
    d.verdict = verdictOf(d, o.target_radius);
  }
  return out;
}

AcceptanceEstimate estimateAcceptance(const scene::Scene& scene, double gamma,
                                      std::uint64_t samples, std::uint64_t seed, int threads) {
  AcceptanceEstimate out;
  out.gamma = gamma;
  out.samples = samples;
  if (samples == 0) return out;
  const SamplingProblem problem = sceneProblem(scene);
  const AcceptThresholds thr = sceneThresholds(scene);
  RandomParams random;
  random.seeded = true;
  random.seed = seed;
  constexpr std::uint64_t kBlock = 1024;
  const std::uint64_t blocks = (samples + kBlock - 1) / kBlock;
  std::atomic<std::uint64_t> next{0}, accepted{0};
  core::WorkerError error;
  core::runOnThreads(core::resolveThreads(threads), error, [&] {
    auto ev = problem.make_evaluator();
    double phi[kMaxSections], alpha[kMaxTubes];
    VertexRecord v;
    std::uint64_t mine = 0;
    for (std::uint64_t b; !error.failed() && (b = next.fetch_add(1)) < blocks;) {
      // The block streams of the roadmap builder; the gamma is folded into the stage word so
      // each gamma has its own stream.
      std::mt19937 engine = blockEngine(random, static_cast<std::uint32_t>(gamma * 1e6), b);
      const std::uint64_t n = std::min(kBlock, samples - b * kBlock);
      for (std::uint64_t i = 0; i < n; ++i) {
        drawSample(engine, problem, gamma, phi, alpha);
        if (ev->evaluate(phi, alpha, thr, v)) ++mine;
      }
    }
    accepted += mine;
  });
  out.accepted = accepted;
  return out;
}

FeasibilityReport checkFeasibility(const scene::Scene& scene, const Roadmap* roadmap,
                                   const FeasibilityOptions& o) {
  FeasibilityReport r;
  if (o.samples > 0) {
    r.acceptance.push_back(estimateAcceptance(scene, 1.0, o.samples, o.seed, o.threads));
    for (double g : o.gammas) {
      r.acceptance.push_back(estimateAcceptance(scene, g, o.samples, o.seed, o.threads));
    }
  }
  const Eigen::Isometry3d X_BW = scene.X_WB.inverse();
  for (std::size_t k = 0; k < scene.targets_W.size(); ++k) {
    TargetCoverage t;
    t.index = static_cast<int>(k);
    t.p_WT = scene.targets_W[k];
    t.distance_from_base = (t.p_WT - scene.X_WB.translation()).norm();
    r.targets.push_back(t);
  }
  if (!roadmap) {
    r.problems.push_back("no roadmap given: target coverage not checked");
    return r;
  }
  r.roadmap_checked = true;
  const std::size_t n = roadmap->numVertices();
  // One pass over the tips: nearest vertex and candidates per target (13 targets: a linear
  // scan is O(13 V), cheaper than building a tree for one query each).
  std::vector<std::vector<std::uint32_t>> cand(r.targets.size());
  std::vector<Eigen::Vector3d> p_BT;
  for (const auto& t : r.targets) p_BT.push_back(X_BW * t.p_WT);
  std::vector<double> best(r.targets.size(), INFINITY);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d tip = roadmap->tip(i);
    for (std::size_t k = 0; k < p_BT.size(); ++k) {
      const double d = (tip - p_BT[k]).norm();
      if (d < best[k]) {
        best[k] = d;
        r.targets[k].nearest_vertex = static_cast<std::int64_t>(i);
      }
      if (d <= o.target_radius) cand[k].push_back(static_cast<std::uint32_t>(i));
    }
  }
  std::uint32_t num_comp = 0;
  const auto label = componentLabels(n, roadmap->csrOffsets(), roadmap->csrNeighbours(), &num_comp);
  r.every_target_covered = !r.targets.empty();
  r.visitable_in_order = !r.targets.empty();
  std::vector<std::uint32_t> prev_components;
  for (std::size_t k = 0; k < r.targets.size(); ++k) {
    TargetCoverage& t = r.targets[k];
    t.nearest = std::isfinite(best[k]) ? best[k] : -1;
    t.candidates = cand[k].size();
    char buf[160];
    if (t.candidates < o.min_candidates) {
      r.every_target_covered = false;
      std::snprintf(buf, sizeof buf,
                    "target %zu: %zu vertices within %.2f mm (needs %zu; nearest %.2f mm)", k + 1,
                    t.candidates, o.target_radius * 1e3, o.min_candidates, t.nearest * 1e3);
      r.problems.push_back(buf);
    }
    std::vector<std::uint32_t> comps;
    for (std::uint32_t v : cand[k]) comps.push_back(label[v]);
    std::sort(comps.begin(), comps.end());
    comps.erase(std::unique(comps.begin(), comps.end()), comps.end());
    if (k > 0) {
      std::vector<std::uint32_t> shared;
      std::set_intersection(prev_components.begin(), prev_components.end(), comps.begin(),
                            comps.end(), std::back_inserter(shared));
      if (shared.empty()) {
        r.visitable_in_order = false;
        std::snprintf(buf, sizeof buf,
                      "targets %zu and %zu: no roadmap path (their vertices share no component)", k,
                      k + 1);
        r.problems.push_back(buf);
      } else {
        t.component = shared.front();
      }
    }
    prev_components = std::move(comps);
  }
  // Why each uncovered target is not covered.
  std::vector<std::size_t> uncovered;
  std::vector<Eigen::Vector3d> uncovered_W;
  for (std::size_t k = 0; k < r.targets.size(); ++k) {
    if (r.targets[k].candidates < o.min_candidates) {
      uncovered.push_back(k);
      uncovered_W.push_back(r.targets[k].p_WT);
    }
  }
  if (o.diagnose_samples > 0 && !uncovered.empty()) {
    const auto diag = diagnoseTargets(scene, uncovered_W, o, roadmap);
    for (std::size_t j = 0; j < uncovered.size(); ++j) r.targets[uncovered[j]].diagnosis = diag[j];
  }
  r.feasible = r.every_target_covered && r.visitable_in_order;
  return r;
}

std::int64_t suggestStartVertex(const Roadmap& roadmap) {
  const std::size_t n = roadmap.numVertices();
  if (n == 0) return -1;
  std::vector<std::uint32_t> label;
  const std::uint32_t largest = largestComponent(roadmap, label);
  std::int64_t best = -1;
  double best_sum = INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] != largest) continue;
    const double sum = roadmap.phi(i).sum();
    if (sum < best_sum) best_sum = sum, best = static_cast<std::int64_t>(i);
  }
  return best;
}

std::vector<Eigen::Vector3d> suggestFloorTargets(const scene::Scene& scene, const Roadmap& roadmap,
                                                 const TargetSuggestionOptions& o) {
  const std::size_t n = roadmap.numVertices();
  std::vector<Eigen::Vector3d> out;
  if (n == 0 || o.count <= 0) return out;
  std::vector<std::uint32_t> label;
  const std::uint32_t largest = largestComponent(roadmap, label);
  const VertexSet vs = roadmap.vertexSet();
  const TipIndex index(vs);
  const Eigen::Vector3d along = o.along_W.normalized();
  struct Pick {
    Eigen::Vector3d p_W;
    double t;  // coordinate along the task direction
    std::size_t cover;
  };
  std::vector<Pick> picks;
  std::vector<std::uint32_t> hits;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] != largest) continue;
    const Eigen::Vector3d p_W = scene.X_WB * Eigen::Vector3d(roadmap.tip(i));
    // Height above the floor: first step straight down (world -z) that leaves the free space.
    double floor = -1;
    for (double h = 0.5e-3; h <= o.floor_max + 1e-12; h += 0.5e-3) {
      if (!scene.anatomy->inside(p_W - Eigen::Vector3d(0, 0, h))) {
        floor = h;
        break;
      }
    }
    if (floor < 0) continue;
    const Eigen::Vector3d p_B = roadmap.tip(i);
    index.radius(p_B.data(), o.radius, hits);
    if (hits.size() < o.min_candidates) continue;
    picks.push_back({p_W, p_W.dot(along), hits.size()});
  }
  if (picks.empty()) return out;
  std::sort(picks.begin(), picks.end(), [](const Pick& a, const Pick& b) { return a.t < b.t; });
  // The span the candidates cover, without the 2 % stragglers at either end.
  const double t0 = picks[picks.size() / 50].t, t1 = picks[picks.size() - 1 - picks.size() / 50].t;
  const double bin = (t1 - t0) / o.count;
  std::size_t j = picks.size() / 50;
  for (int b = 0; b < o.count; ++b) {
    const double hi = b + 1 == o.count ? t1 + 1e-12 : t0 + (b + 1) * bin;
    const Pick* best = nullptr;
    for (; j < picks.size() && picks[j].t < hi; ++j) {
      const Pick& c = picks[j];
      if (!out.empty() && (c.p_W - out.back()).norm() < o.min_spacing) continue;
      if (!best || c.cover > best->cover) best = &c;
    }
    if (best) out.push_back(best->p_W);
  }
  return out;
}

std::vector<Eigen::Vector3d> suggestRouteTargets(const scene::Scene& scene, const Roadmap& roadmap,
                                                 const RouteSuggestionOptions& o) {
  std::vector<Eigen::Vector3d> out;
  const std::size_t n = roadmap.numVertices();
  if (n == 0 || o.count <= 0) return out;
  std::vector<std::uint32_t> label;
  const std::uint32_t largest = largestComponent(roadmap, label);
  const VertexSet vs = roadmap.vertexSet();
  const TipIndex index(vs);
  // Candidates: per cell, the best-covered tip of the largest component within the wall band.
  struct Cand {
    Eigen::Vector3d p_W;
    double score;
  };
  std::map<std::array<std::int64_t, 3>, Cand> cells;
  std::vector<std::uint32_t> hits;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] != largest) continue;
    const Eigen::Vector3d p_W = scene.X_WB * Eigen::Vector3d(roadmap.tip(i));
    const double wall = scene.anatomy->signedDistance(p_W);
    if (wall < o.wall_min || wall > o.wall_max) continue;
    const std::array<std::int64_t, 3> key{static_cast<std::int64_t>(std::floor(p_W.x() / o.cell)),
                                          static_cast<std::int64_t>(std::floor(p_W.y() / o.cell)),
                                          static_cast<std::int64_t>(std::floor(p_W.z() / o.cell))};
    const auto it = cells.find(key);
    if (it != cells.end() && it->second.score >= std::log(50.0)) continue;
    const Eigen::Vector3d p_B = roadmap.tip(i);
    index.radius(p_B.data(), o.radius, hits);
    if (hits.size() < o.min_candidates) continue;
    const double score = std::log(static_cast<double>(std::min<std::size_t>(hits.size(), 50)));
    if (it == cells.end())
      cells.emplace(key, Cand{p_W, score});
    else if (score > it->second.score)
      it->second = Cand{p_W, score};
  }
  std::vector<Cand> cand;
  cand.reserve(cells.size());
  for (const auto& kv : cells) cand.push_back(kv.second);
  const std::size_t m = cand.size();
  // Which side of the midline: -1 the base's side, +1 the other, 0 within the margin.
  const double base_sign = scene.X_WB.translation().x() >= o.midline_x ? 1.0 : -1.0;
  auto side = [&](const Eigen::Vector3d& p) {
    const double u = -base_sign * (p.x() - o.midline_x);
    return u <= -o.side_margin ? -1 : (u >= o.side_margin ? 1 : 0);
  };
  const int half = o.count / 2;
  auto allowed = [&](int k, const Eigen::Vector3d& p) {
    if (k < half) return side(p) == -1;
    if (k >= o.count - half) return side(p) == 1;
    return true;
  };
  std::vector<std::vector<std::uint32_t>> next(m);
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = 0; b < m; ++b) {
      const double d = (cand[a].p_W - cand[b].p_W).norm();
      if (d >= o.min_leg && d <= o.max_leg) next[a].push_back(static_cast<std::uint32_t>(b));
    }
  }
  struct State {
    std::vector<std::uint32_t> seq;
    double length = 0, score = 0;
  };
  std::vector<State> beam;
  for (std::size_t a = 0; a < m; ++a) {
    if (allowed(0, cand[a].p_W))
      beam.push_back({{static_cast<std::uint32_t>(a)}, 0.0, cand[a].score});
  }
  auto prune = [&](std::vector<State>& states) {
    // Best first (ties by sequence: deterministic), one state per last target.
    std::sort(states.begin(), states.end(), [](const State& x, const State& y) {
      return x.score != y.score ? x.score > y.score : x.seq < y.seq;
    });
    std::vector<char> seen(m, 0);
    std::vector<State> kept;
    for (State& st : states) {
      if (static_cast<int>(kept.size()) >= o.beam) break;
      if (seen[st.seq.back()]) continue;
      seen[st.seq.back()] = 1;
      kept.push_back(std::move(st));
    }
    states = std::move(kept);
  };
  prune(beam);
  for (int k = 1; k < o.count && !beam.empty(); ++k) {
    const int left = o.count - 1 - k;  // legs after this one
    std::vector<State> grown;
    for (const State& st : beam) {
      const std::uint32_t last = st.seq.back();
      for (const std::uint32_t b : next[last]) {
        const Eigen::Vector3d& p = cand[b].p_W;
        if (!allowed(k, p)) continue;
        bool far = true;
        for (const std::uint32_t e : st.seq) {
          if ((cand[e].p_W - p).norm() < o.min_leg) {
            far = false;
            break;
          }
        }
        if (!far) continue;
        const double len = st.length + (p - cand[last].p_W).norm();
        if (len + left * o.min_leg > o.max_route + 1e-12) continue;
        if (len + left * o.max_leg < o.min_route - 1e-12) continue;
        State g{st.seq, len, st.score + cand[b].score};
        g.seq.push_back(b);
        grown.push_back(std::move(g));
      }
    }
    prune(grown);
    beam = std::move(grown);
  }
  if (beam.empty() || static_cast<int>(beam.front().seq.size()) != o.count) return out;
  for (const std::uint32_t i : beam.front().seq) out.push_back(cand[i].p_W);
  return out;
}

}  // namespace ctr::roadmap
