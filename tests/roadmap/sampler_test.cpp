#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

TEST(Sampler, BlockStreamsAreReproducibleAndDistinct) {
  RandomParams r;
  r.seeded = true;
  r.seed = test::testSeed();
  auto a = blockEngine(r, 0, 7), b = blockEngine(r, 0, 7), c = blockEngine(r, 0, 8),
       d = blockEngine(r, 1, 7);
  const auto x = a();
  EXPECT_EQ(x, b());
  EXPECT_NE(x, c());
  EXPECT_NE(x, d());
  RandomParams u;
  drawEntropy(u);
  RandomParams u2 = u;
  EXPECT_EQ(blockEngine(u, 2, 3)(), blockEngine(u2, 2, 3)());
}

TEST(Sampler, SamplesFollowEquations5And6) {
  // (5) is a power (SPEC 3, corrected): phi_k = phi_k^max u^gamma, so P(phi_k <= x phi_k^max)
  // = x^(1/gamma). Checked against that closed form by a Kolmogorov-Smirnov distance, and the
  // median against 0.5^gamma; (6): alpha uniform on (-pi, pi).
  SamplingProblem p = syntheticProblem();
  p.phi_max = {0.01, 0.02, 0.03};
  const auto seed = static_cast<std::uint32_t>(test::testSeed());
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", static_cast<unsigned>(seed));
  for (const double gamma : {0.12, 0.25, 0.7, 1.0}) {
    std::mt19937 e(seed);
    double phi[kMaxSections], a[kMaxTubes];
    const int n = 20000;
    std::vector<double> x[3], al;
    for (int i = 0; i < n; ++i) {
      drawSample(e, p, gamma, phi, a);
      for (int k = 0; k < 3; ++k) {
        ASSERT_GT(phi[k], 0.0);
        ASSERT_LE(phi[k], p.phi_max[k]);
        x[k].push_back(phi[k] / p.phi_max[k]);
      }
      for (int t = 0; t < 4; ++t) {
        ASSERT_GT(a[t], -kPi);
        ASSERT_LT(a[t], kPi);
        al.push_back(a[t]);
      }
    }
    for (int k = 0; k < 3; ++k) {
      std::sort(x[k].begin(), x[k].end());
      double ks = 0;
      for (int i = 0; i < n; ++i) {
        const double cdf = std::pow(x[k][i], 1.0 / gamma);
        ks = std::max({ks, std::abs(cdf - double(i) / n), std::abs(cdf - double(i + 1) / n)});
      }
      // Critical value of the KS distance at alpha = 0.001: 1.95 / sqrt(n).
      EXPECT_LT(ks, 1.95 / std::sqrt(double(n))) << "gamma " << gamma << " section " << k;
      EXPECT_NEAR(x[k][n / 2], std::pow(0.5, gamma), 0.02) << "gamma " << gamma;
    }
    std::sort(al.begin(), al.end());
    EXPECT_NEAR(al[al.size() / 2], 0.0, 0.05);
  }
}

TEST(Sampler, ResamplePolyline) {
  std::vector<double> s = {0, 0.004, 0.0105};
  std::vector<Eigen::Vector3d> p = {{0, 0, 0}, {0, 0, 0.004}, {0, 0, 0.0105}};
  std::vector<Eigen::Vector3d> out;
  resamplePolyline(s.data(), p.data(), 3, 1e-3, out);
  ASSERT_EQ(out.size(), 12u);  // 0, 1, ..., 10 mm, then the tip at 10.5 mm
  for (int j = 0; j <= 10; ++j) EXPECT_NEAR(out[j].z(), j * 1e-3, 1e-12);
  EXPECT_NEAR(out.back().z(), 0.0105, 1e-15);
}

TEST(Ledger, SameVerticesHoweverBlocksAreSplit) {
  const SamplingProblem p = syntheticProblem();
  RandomParams r;
  r.seeded = true;
  r.seed = test::testSeed();
  r.block_size = 64;
  const std::vector<StageSpec> stages = {{0.5, 300, {}}, {0.9, 200, {}}};
  auto ev = p.make_evaluator();
  // Reference: blocks in order.
  auto run = [&](unsigned shuffle_seed) {
    BlockLedger l(stages, r.block_size);
    std::mt19937 g(shuffle_seed);
    std::vector<BlockLedger::Assignment> pending;
    while (!l.done()) {
      for (int i = 0; i < 5; ++i) {
        auto a = l.next();
        if (a.valid) pending.push_back(a);
      }
      std::shuffle(pending.begin(), pending.end(), g);
      const std::size_t take = 1 + g() % pending.size();
      for (std::size_t i = 0; i < take && !pending.empty(); ++i) {
        auto a = pending.back();
        pending.pop_back();
        l.submit(evaluateBlock(p, *ev, r, stages[a.stage], a.stage, a.block));
      }
    }
    return l.assemble(p.dims);
  };
  const VertexSet a = run(1), b = run(2);
  ASSERT_EQ(a.size(), 500u);
  EXPECT_EQ(a.phi, b.phi);
  EXPECT_EQ(a.alpha_tip, b.alpha_tip);
  EXPECT_EQ(a.stage, b.stage);
}

TEST(Sampling, ThreadCountDoesNotChangeSeededResult) {
  const SamplingProblem p = syntheticProblem();
  RandomParams r;
  r.seeded = true;
  r.seed = test::testSeed();
  r.block_size = 256;
  const std::vector<StageSpec> stages = makeSchedule({0.3, 0.9}, 2000, {});
  SamplingOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  RandomParams r1 = r, r2 = r;
  const auto a = sampleVertices(p, stages, r1, o1);
  const auto b = sampleVertices(p, stages, r2, o2);
  ASSERT_TRUE(a.complete);
  ASSERT_EQ(a.vertices.size(), 2000u);
  EXPECT_EQ(a.vertices.phi, b.vertices.phi);
  EXPECT_EQ(a.vertices.alpha_base, b.vertices.alpha_base);
  EXPECT_EQ(a.stats[0].evaluated, b.stats[0].evaluated);
  // Every accepted vertex passes (7) again and lies within phi^max.
  auto ev = p.make_evaluator();
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    VertexRecord v = a.vertices.record(i);
    VertexRecord again;
    ASSERT_TRUE(ev->evaluate(v.phi.data(), v.alpha_tip.data(), stages[v.stage].thresholds, again));
    EXPECT_EQ(again.tip, v.tip);
    for (int k = 0; k < 3; ++k) EXPECT_LE(v.phi[k], p.phi_max[k]);
  }
  EXPECT_NE(formatSummary(a.stats).find("0.30"), std::string::npos);
}

}  // namespace
}  // namespace ctr::roadmap

namespace ctr::roadmap {
namespace {

TEST(Sampler, ASupervisorFailureStopsTheWorkersAndIsRethrown) {
  // The progress callback (the supervising thread's own work) throws: the workers are stopped
  // and joined and the error reaches the caller; no std::terminate from a running std::thread.
  SyntheticOptions so;
  so.eval_cost_us = 50;  // slow enough that the callback fires mid-run
  const SamplingProblem p = syntheticProblem(so);
  RandomParams r;
  r.seeded = true;
  r.seed = 3;
  r.block_size = 64;
  SamplingOptions o;
  o.threads = 2;
  o.progress_interval_s = 0.0;
  int calls = 0;
  o.progress = [&](const Progress&) {
    if (++calls == 2) throw std::runtime_error("progress sink gone");
  };
  try {
    sampleVertices(p, makeSchedule({1.0}, 200000, {}), r, o);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("progress sink gone"), std::string::npos) << e.what();
  }
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace ctr::roadmap
