// Post-processing (issue 20) on a roadmap built by the real builder on the synthetic scene: the
// shortcut chain never lengthens the path in (9) nor in tip length, every chain point and every
// sample's warm start passes (7) when re-evaluated apart from the planner, and so do eight
// configurations between every two consecutive chain points (the step rule's claim, checked
// finer than it checks); results are deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <stdexcept>

#include "ctr/core/units.h"
#include "ctr/planner/path_quality.h"
#include "ctr/planner/planner.h"
#include "ctr/planner/shortcut.h"
#include "ctr/planner/weight.h"
#include "ctr/roadmap/build.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::planner {
namespace {

// A roadmap built by the real builder on the synthetic scene, its raw planner (one thread,
// 6 mm target radius), evaluator and strictest thresholds; `tag` names the build's files.
struct SyntheticRig {
  std::uint64_t seed = test::testSeed();
  roadmap::SamplingProblem problem = roadmap::syntheticProblem();
  std::shared_ptr<const roadmap::Roadmap> r;
  PlannerOptions o;
  std::unique_ptr<Planner> raw;
  std::unique_ptr<roadmap::SampleEvaluator> ev;
  roadmap::AcceptThresholds thr;
  explicit SyntheticRig(const char* tag) {
    const roadmap::BuildRequest q = test::syntheticBuildRequest(tag, seed);
    if (!roadmap::buildRoadmap(problem, q).complete) throw std::runtime_error("build failed");
    r = roadmap::Roadmap::open(q.out_path);
    o.threads = 1;
    o.target_radius = 6e-3;
    raw = std::make_unique<Planner>(r, problem, Eigen::Isometry3d::Identity(), o);
    ev = problem.make_evaluator();
    thr = strictestThresholds(*r);
  }
};

// A chain that goes out and comes back, as roadmap edges: A*'s path from vertex a towards b's
// tip, then from where it ended towards back_to's tip (by `back`). Empty where either fails.
std::vector<std::uint32_t> outAndBack(const SyntheticRig& rig, const Planner& back, std::uint32_t a,
                                      std::uint32_t b, std::uint32_t back_to) {
  const PlanResult out =
      rig.raw->plan(rig.raw->vertexConfiguration(a), Eigen::Vector3d(rig.r->tip(b)));
  if (out.status != PlanStatus::kFound) return {};
  const PlanResult home =
      back.plan(back.vertexConfiguration(out.target_vertex), Eigen::Vector3d(rig.r->tip(back_to)));
  if (home.status != PlanStatus::kFound) return {};
  std::vector<std::uint32_t> path = out.path_vertices;
  path.insert(path.end(), home.path_vertices.begin() + 1, home.path_vertices.end());
  return path;
}

TEST(PlannerPostProcess, SafeShorterDeterministic) {
  const auto seed = test::testSeed();
  roadmap::SamplingProblem problem = roadmap::syntheticProblem();
  const roadmap::BuildRequest q = test::syntheticBuildRequest("post", seed);
  ASSERT_TRUE(roadmap::buildRoadmap(problem, q).complete);
  const auto r = roadmap::Roadmap::open(q.out_path);
  PlannerOptions o;
  o.threads = 1;
  o.target_radius = 6e-3;
  Planner raw(r, problem, Eigen::Isometry3d::Identity(), o);
  o.post_process = true;
  Planner post(r, problem, Eigen::Isometry3d::Identity(), o);
  auto ev = problem.make_evaluator();
  const roadmap::AcceptThresholds thr = strictestThresholds(*r);
  const roadmap::Dims dims = r->dims();
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::uint32_t> pick(
      0, static_cast<std::uint32_t>(r->numVertices() - 1));
  int found = 0, improved = 0, between = 0, goal_changes = 0;
  for (int k = 0; k < 25; ++k) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    const Eigen::Vector3d target = Eigen::Vector3d(r->tip(b));
    const PlanResult p0 = raw.plan(raw.vertexConfiguration(a), target);
    const PlanResult p1 = post.plan(post.vertexConfiguration(a), target);
    ASSERT_EQ(p0.status, p1.status);
    if (p1.status != PlanStatus::kFound) continue;
    ++found;
    EXPECT_EQ(p0.path_vertices, p1.path_vertices);
    EXPECT_EQ(p0.cost, p1.cost);
    // Never longer: the chain in (9) and in tip length, the guidance curve in length.
    EXPECT_LE(p1.shortcut.cost_after, p1.shortcut.cost_before * (1 + 1e-12) + 1e-15);
    EXPECT_LE(p1.shortcut.tip_after, p1.shortcut.tip_before * (1 + 1e-12) + 1e-15);
    EXPECT_LE(p1.path_length, p0.path_length * (1 + 1e-12));
    if (p1.improved) {
      ++improved;
      EXPECT_LT(p1.path_length, p0.path_length);
      EXPECT_EQ(p1.raw_samples.size(), p0.samples.size());
    }
    // Every sample's warm start passes (7), re-evaluated here.
    for (const PathSample& s : p1.samples) {
      roadmap::VertexRecord rec;
      ASSERT_TRUE(ev->evaluate(s.phi.data(), s.alpha_tip.data(), thr, rec));
    }
    // The path ends at a vertex of V^T (A*'s target unless the loop pass chose another goal),
    // at that vertex's tip.
    EXPECT_NE(std::find(p1.targets.begin(), p1.targets.end(), p1.end_vertex), p1.targets.end());
    EXPECT_LT((p1.samples.back().p_W - Eigen::Vector3d(r->tip(p1.end_vertex))).norm(), 1e-12);
    EXPECT_LE((Eigen::Vector3d(r->tip(p1.end_vertex)) - target).norm(), o.target_radius + 1e-12);
    if (!p1.improved) {
      EXPECT_EQ(p1.end_vertex, p1.target_vertex);
    }
    goal_changes += p1.shortcut.goal_changes;
    // The chain itself, and eight configurations between each two of its points.
    ShortcutStats st;
    const auto chain = shortcutPath(*r, *ev, thr, p1.path_vertices, o.shortcut, &st, &p1.targets);
    EXPECT_EQ(st.improved, p1.shortcut.improved);
    EXPECT_EQ(st.goal_changes, p1.shortcut.goal_changes);
    if (p1.improved) {
      EXPECT_EQ(chain.back().vertex, p1.end_vertex);
    }
    for (std::size_t c = 0; c < chain.size(); ++c) {
      roadmap::VertexRecord rec;
      ASSERT_TRUE(ev->evaluate(chain[c].phi.data(), chain[c].alpha_tip.data(), thr, rec));
      const bool edge = c > 0 && chain[c].vertex != 0xffffffffu &&
                        chain[c - 1].vertex != 0xffffffffu &&
                        chain[c].path_index == chain[c - 1].path_index + 1;
      if (c == 0 || edge) continue;  // an A* edge kept as it is: not a shortcut's claim
      // The step rule between two checks, as the controller claims it: the centre line moved by
      // at most slack_fraction of the earlier point's d_col slack, d_sta by as much of its own.
      const ChainPoint& prev = chain[c - 1];
      EXPECT_LE(centrelineDisplacement(prev.centreline, chain[c].centreline),
                o.shortcut.slack_fraction * (prev.d_col - thr.d_col) * (1 + 1e-9))
          << "query " << k << " point " << c;
      EXPECT_LE(std::abs(chain[c].d_sta - prev.d_sta),
                o.shortcut.slack_fraction * (prev.d_sta - thr.d_sta) * (1 + 1e-9))
          << "query " << k << " point " << c;
      for (int m = 1; m < 8; ++m) {
        const double t = m / 8.0;
        std::array<double, roadmap::kMaxSections> phi{};
        std::array<double, roadmap::kMaxTubes> alpha{};
        for (int s = 0; s < dims.num_sections; ++s) {
          const auto u = static_cast<std::size_t>(s);
          phi[u] = chain[c - 1].phi[u] + t * (chain[c].phi[u] - chain[c - 1].phi[u]);
        }
        for (int s = 0; s < dims.num_tubes; ++s) {
          const auto u = static_cast<std::size_t>(s);
          alpha[u] = chain[c - 1].alpha_tip[u] +
                     t * ctr::core::wrapPiRound(chain[c].alpha_tip[u] - chain[c - 1].alpha_tip[u]);
        }
        ASSERT_TRUE(ev->evaluate(phi.data(), alpha.data(), thr, rec)) << "query " << k;
        ++between;
      }
    }
    // Deterministic.
    const PlanResult p2 = post.plan(post.vertexConfiguration(a), target);
    ASSERT_EQ(p2.samples.size(), p1.samples.size());
    for (std::size_t s = 0; s < p1.samples.size(); ++s) {
      ASSERT_EQ(p2.samples[s].p_W, p1.samples[s].p_W);
      ASSERT_EQ(p2.samples[s].phi, p1.samples[s].phi);
    }
  }
  std::printf(
      "%d found, %d improved, %d configurations between chain points re-checked, "
      "%d paths ended at another goal\n",
      found, improved, between, goal_changes);
  EXPECT_GT(found, 10);
  EXPECT_GT(improved, 0);
}

// The coarse-to-fine probes give a segment through a forbidden region up after a few
// evaluations: over the same queries the post-processing evaluates (7) less often with them
// than walking every segment from its start (probe_levels 0), and every chain it returns still
// passes (7) point by point (counts, not timings).
TEST(PlannerPostProcess, ProbesSpareEvaluations) {
  const SyntheticRig rig("probe");
  ShortcutOptions probed = rig.o.shortcut, walked = rig.o.shortcut;
  walked.probe_levels = 0;
  std::mt19937_64 rng(rig.seed);
  std::uniform_int_distribution<std::uint32_t> pick(
      0, static_cast<std::uint32_t>(rig.r->numVertices() - 1));
  long ev_probed = 0, ev_walked = 0, failed_probed = 0, failed_walked = 0;
  for (int k = 0; k < 25; ++k) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    const PlanResult p =
        rig.raw->plan(rig.raw->vertexConfiguration(a), Eigen::Vector3d(rig.r->tip(b)));
    if (p.status != PlanStatus::kFound || p.path_vertices.size() < 3) continue;
    ShortcutStats sp, sw;
    const auto chain = shortcutPath(*rig.r, *rig.ev, rig.thr, p.path_vertices, probed, &sp);
    shortcutPath(*rig.r, *rig.ev, rig.thr, p.path_vertices, walked, &sw);
    ev_probed += sp.evaluations;
    ev_walked += sw.evaluations;
    failed_probed += sp.tried - sp.taken;
    failed_walked += sw.tried - sw.taken;
    for (const ChainPoint& cp : chain) {
      roadmap::VertexRecord rec;
      ASSERT_TRUE(rig.ev->evaluate(cp.phi.data(), cp.alpha_tip.data(), rig.thr, rec))
          << "query " << k;
    }
  }
  std::printf("evaluations of (7): %ld with probes, %ld walking (%ld / %ld shortcuts not taken)\n",
              ev_probed, ev_walked, failed_probed, failed_walked);
  ASSERT_GT(ev_walked, 0);
  EXPECT_LT(ev_probed, ev_walked);
}

// (9) summed along a chain, from the public criteria (weight.h), apart from the pass's own sum.
double chainCost(const roadmap::Roadmap& r, const std::vector<ChainPoint>& chain) {
  double sum = 0;
  for (std::size_t k = 1; k < chain.size(); ++k) {
    ConfigView a{chain[k - 1].phi.data(), chain[k - 1].alpha_base.data(),
                 chain[k - 1].p_BTip.data(), &chain[k - 1].centreline};
    ConfigView b{chain[k].phi.data(), chain[k].alpha_base.data(), chain[k].p_BTip.data(),
                 &chain[k].centreline};
    PairTerms t = pairTerms(r.dims(), a, b);
    addCentrelines(t, a, b);
    sum += t.weight(r.edgeParams());
  }
  return sum;
}

double chainTip(const std::vector<ChainPoint>& chain) {
  double l = 0;
  for (std::size_t k = 1; k < chain.size(); ++k)
    l += (chain[k].p_BTip - chain[k - 1].p_BTip).norm();
  return l;
}

// The loop pass's promise for one chain: not longer in tip length, not higher in (9), and every
// point passes (7) re-evaluated by the scene's own evaluator.
void expectKeptPromise(const SyntheticRig& rig, const std::vector<ChainPoint>& chain, double tip0,
                       double cost0, int k) {
  EXPECT_LE(chainTip(chain), tip0 * (1 + 1e-12)) << "query " << k;
  EXPECT_LE(chainCost(*rig.r, chain), cost0 * (1 + 1e-12) + 1e-15) << "query " << k;
  for (const ChainPoint& p : chain) {
    roadmap::VertexRecord rec;
    EXPECT_TRUE(rig.ev->evaluate(p.phi.data(), p.alpha_tip.data(), rig.thr, rec)) << "query " << k;
  }
}

// The loop pass on chains that go out and come back (A*'s path a -> b, then b's end back to a's
// tip, as roadmap edges, no shortcut): where the pass removes a loop, the chain is shorter in tip
// length, not higher in (9), every point passes (7) re-evaluated, the ends stay. Over the
// seeded queries at least one loop goes (the synthetic space is mostly free).
TEST(PlannerPostProcess, LoopsAreRemovedSafely) {
  const SyntheticRig rig("loops");
  std::mt19937_64 rng(rig.seed);
  std::uniform_int_distribution<std::uint32_t> pick(
      0, static_cast<std::uint32_t>(rig.r->numVertices() - 1));
  int looped = 0, removed = 0;
  for (int k = 0; k < 25; ++k) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    const std::vector<std::uint32_t> path = outAndBack(rig, *rig.raw, a, b, a);
    if (path.empty()) continue;
    std::vector<ChainPoint> chain = vertexChain(*rig.r, *rig.ev, path);
    std::vector<Eigen::Vector3d> tips;
    for (const ChainPoint& p : chain) tips.push_back(p.p_BTip);
    if (!(selfApproach(tips, rig.o.shortcut.loop_min_arc) < rig.o.shortcut.loop_max_gap)) continue;
    ++looped;
    const double tip0 = chainTip(chain), cost0 = chainCost(*rig.r, chain);
    const Eigen::Vector3d first = chain.front().p_BTip, last = chain.back().p_BTip;
    ShortcutStats st;
    removeLoops(*rig.r, *rig.ev, rig.thr, chain, rig.o.shortcut, &st);
    EXPECT_EQ(chain.front().p_BTip, first);
    EXPECT_EQ(chain.back().p_BTip, last);
    EXPECT_EQ(chain.back().vertex, path.back());
    expectKeptPromise(rig, chain, tip0, cost0, k);
    if (st.loops_removed > 0) {
      ++removed;
      EXPECT_LT(chainTip(chain), tip0) << "query " << k;
    }
  }
  std::printf("seed %llu: %d looped chains, %d with loops removed\n",
              static_cast<unsigned long long>(rig.seed), looped, removed);
  ASSERT_GT(looped, 0);
  EXPECT_GT(removed, 0);
}

// (7) as the synthetic scene's, with a wall across one joint-space segment: every configuration
// strictly between a and b (within 1e-9 of the segment, as the pass interpolates it: phi
// linearly, alpha^T along the shorter way round) fails. A loop whose own segment is that one can
// then only be cut by ending elsewhere.
class WalledEvaluator : public roadmap::SampleEvaluator {
 public:
  WalledEvaluator(roadmap::SampleEvaluator& inner, const ChainPoint& a, const ChainPoint& b,
                  const roadmap::Dims& dims)
      : inner_(inner), a_(a), dims_(dims) {
    for (int k = 0; k < dims.num_sections; ++k) {
      d_.push_back(b.phi[static_cast<std::size_t>(k)] - a.phi[static_cast<std::size_t>(k)]);
    }
    for (int i = 0; i < dims.num_tubes; ++i) {
      d_.push_back(core::wrapPiRound(b.alpha_tip[static_cast<std::size_t>(i)] -
                                     a.alpha_tip[static_cast<std::size_t>(i)]));
    }
  }
  bool evaluate(const double* phi, const double* alpha_tip, const roadmap::AcceptThresholds& thr,
                roadmap::VertexRecord& out) override {
    if (onWall(phi, alpha_tip)) {
      ++refused;
      return false;
    }
    return inner_.evaluate(phi, alpha_tip, thr, out);
  }
  void centreline(const double* phi, const double* alpha_tip, double step,
                  std::vector<Eigen::Vector3d>& out) override {
    inner_.centreline(phi, alpha_tip, step, out);
  }
  int refused = 0;

 private:
  bool onWall(const double* phi, const double* alpha_tip) const {
    std::vector<double> x;  // the offset from a
    for (int k = 0; k < dims_.num_sections; ++k) {
      x.push_back(phi[k] - a_.phi[static_cast<std::size_t>(k)]);
    }
    for (int i = 0; i < dims_.num_tubes; ++i) {
      x.push_back(core::wrapPiRound(alpha_tip[i] - a_.alpha_tip[static_cast<std::size_t>(i)]));
    }
    double dd = 0, dx = 0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      dd += d_[j] * d_[j];
      dx += x[j] * d_[j];
    }
    if (dd <= 0) return false;
    const double t = dx / dd;
    if (t <= 1e-9 || t >= 1 - 1e-9) return false;
    double off = 0;
    for (std::size_t j = 0; j < x.size(); ++j) off += (x[j] - t * d_[j]) * (x[j] - t * d_[j]);
    return off < 1e-18;
  }
  roadmap::SampleEvaluator& inner_;
  ChainPoint a_;
  roadmap::Dims dims_;
  std::vector<double> d_;
};

// The goal choice: chains that go out and come back to where they began (as above), whose
// widest loop ends at the chain's end, with the loop's own segment walled off. The pass may end
// the chain at another goal (the roadmap vertices within 6 mm of the end's tip, the end among
// them): where it does, the chain ends at one of them, is shorter in tip length, not higher in
// (9), and every point passes the scene's own (7) re-evaluated. Over the seeded queries at least
// one goal is changed.
TEST(PlannerPostProcess, ALoopAtTheEndIsCutByAnotherGoal) {
  const SyntheticRig rig("goals");
  PlannerOptions to = rig.o;
  to.target_radius = 0.1e-3;  // ends at the vertex asked for
  Planner tight(rig.r, rig.problem, Eigen::Isometry3d::Identity(), to);
  std::mt19937_64 rng(rig.seed);
  std::uniform_int_distribution<std::uint32_t> pick(
      0, static_cast<std::uint32_t>(rig.r->numVertices() - 1));
  int walled = 0, changed = 0;
  for (int k = 0; k < 25; ++k) {
    const std::uint32_t a = pick(rng), b = pick(rng);
    // Back to another vertex whose tip is within 3 mm of a's (the nearest), so that the chain
    // ends elsewhere than it began.
    std::uint32_t c = a;
    double best = 3e-3;
    for (std::uint32_t v = 0; v < rig.r->numVertices(); ++v) {
      const double d = (Eigen::Vector3d(rig.r->tip(v)) - Eigen::Vector3d(rig.r->tip(a))).norm();
      if (v != a && d < best) best = d, c = v;
    }
    if (c == a) continue;
    const std::vector<std::uint32_t> path = outAndBack(rig, tight, a, b, c);
    if (path.empty() || path.back() == a) continue;
    std::vector<ChainPoint> chain = vertexChain(*rig.r, *rig.ev, path);
    std::vector<Eigen::Vector3d> tips;
    std::vector<double> arc(1, 0.0);
    for (const ChainPoint& p : chain) tips.push_back(p.p_BTip);
    for (std::size_t i = 1; i < tips.size(); ++i)
      arc.push_back(arc.back() + (tips[i] - tips[i - 1]).norm());
    const ShortcutOptions& so = rig.o.shortcut;
    const LoopPair loop = widestLoop(tips, arc, so.loop_min_arc, so.loop_max_gap, nullptr);
    if (loop.first >= chain.size() || loop.last + 1 != chain.size()) continue;
    // A chain back at the vertex it began at has a loop of no length in joint space: the pass
    // removes it whole, no goal needed.
    if (chain[loop.first].vertex == chain[loop.last].vertex) continue;
    // The goals: every vertex within 6 mm of the end's tip, by brute force (the end among them),
    // but the loop's start (ending there would not move at all).
    std::vector<std::uint32_t> goals;
    for (std::uint32_t v = 0; v < rig.r->numVertices(); ++v) {
      if (v != chain[loop.first].vertex &&
          (Eigen::Vector3d(rig.r->tip(v)) - tips.back()).norm() <= 6e-3) {
        goals.push_back(v);
      }
    }
    ASSERT_NE(std::find(goals.begin(), goals.end(), path.back()), goals.end());
    ++walled;
    WalledEvaluator wall(*rig.ev, chain[loop.first], chain[loop.last], rig.r->dims());
    const double tip0 = chainTip(chain), cost0 = chainCost(*rig.r, chain);
    const Eigen::Vector3d first = chain.front().p_BTip;
    ShortcutStats st;
    ShortcutOptions one = so;
    one.loop_attempts = 1;  // the widest loop only: the walled one
    removeLoops(*rig.r, wall, rig.thr, chain, one, &st, &goals);
    EXPECT_GT(wall.refused, 0) << "query " << k << ": the loop's own segment was not tried (tried "
                               << st.tried << ", evaluations " << st.evaluations << ", pair "
                               << loop.first << "-" << loop.last << " of " << tips.size() << ")";
    EXPECT_EQ(chain.front().p_BTip, first);
    EXPECT_NE(std::find(goals.begin(), goals.end(), chain.back().vertex), goals.end());
    expectKeptPromise(rig, chain, tip0, cost0, k);
    if (st.loops_removed > 0) {
      EXPECT_LT(chainTip(chain), tip0) << "query " << k;
    }
    if (st.goal_changes > 0) {
      ++changed;
      EXPECT_NE(chain.back().vertex, path.back());
    }
  }
  std::printf("seed %llu: %d walled loops at the end, %d cut at another goal\n",
              static_cast<unsigned long long>(rig.seed), walled, changed);
  ASSERT_GT(walled, 0);
  EXPECT_GT(changed, 0);
}

}  // namespace
}  // namespace ctr::planner
