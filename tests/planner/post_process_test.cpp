// Post-processing (issue 20) on a roadmap built by the real builder on the synthetic scene: the
// shortcut chain never lengthens the path in (9) nor in tip length, every chain point and every
// sample's warm start passes (7) when re-evaluated apart from the planner, and so do eight
// configurations between every two consecutive chain points (the step rule's claim, checked
// finer than it checks); results are deterministic.
#include <gtest/gtest.h>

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
  int found = 0, improved = 0, between = 0;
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
    // The chain itself, and eight configurations between each two of its points.
    ShortcutStats st;
    const auto chain = shortcutPath(*r, *ev, thr, p1.path_vertices, o.shortcut, &st);
    EXPECT_EQ(st.improved, p1.shortcut.improved);
    EXPECT_EQ(chain.back().vertex, p1.path_vertices.back());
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
  std::printf("%d found, %d improved, %d configurations between chain points re-checked\n", found,
              improved, between);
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
    const PlanResult out =
        rig.raw->plan(rig.raw->vertexConfiguration(a), Eigen::Vector3d(rig.r->tip(b)));
    if (out.status != PlanStatus::kFound) continue;
    const PlanResult back = rig.raw->plan(rig.raw->vertexConfiguration(out.target_vertex),
                                          Eigen::Vector3d(rig.r->tip(a)));
    if (back.status != PlanStatus::kFound) continue;
    std::vector<std::uint32_t> path = out.path_vertices;
    path.insert(path.end(), back.path_vertices.begin() + 1, back.path_vertices.end());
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
    EXPECT_LE(chainTip(chain), tip0 * (1 + 1e-12)) << "query " << k;
    EXPECT_LE(chainCost(*rig.r, chain), cost0 * (1 + 1e-12) + 1e-15) << "query " << k;
    for (const ChainPoint& p : chain) {
      roadmap::VertexRecord rec;
      ASSERT_TRUE(rig.ev->evaluate(p.phi.data(), p.alpha_tip.data(), rig.thr, rec))
          << "query " << k;
    }
    if (st.loops_removed > 0) {
      ++removed;
      EXPECT_LT(chainTip(chain), tip0) << "query " << k;
    }
  }
  std::printf("rig.seed %llu: %d looped chains, %d with loops removed\n",
              static_cast<unsigned long long>(rig.seed), looped, removed);
  ASSERT_GT(looped, 0);
  EXPECT_GT(removed, 0);
}

}  // namespace
}  // namespace ctr::planner
