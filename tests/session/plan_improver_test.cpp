// The guidance path's two stages (issue 20, session/plan_improver.h) on the default scene and
// the committed fixture roadmap (tests/data/default-core.rmap):
//   - the improver's result is, to the bit, what Planner::plan gives with post-processing on
//     (the first stage, then the second on another evaluator: on the worker thread for the
//     asynchronous one); a result is taken once, and one for another path id is dropped;
//   - an engine with an improver publishes the first stage at once ("stage=raw") and the
//     improved path on the next tick ("stage=improved", a new path id, shorter), as logged.
// Release suite only (scene generation).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "ctr/planner/planner.h"
#include "ctr/session/engine.h"
#include "ctr/session/plan_improver.h"
#include "ctr/session/session.h"

namespace ctr::session {
namespace {

std::string fixturePath() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return std::string(src ? src : CTR_SOURCE_DIR) + "/tests/data/default-core.rmap";
}

std::string tmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("ctr_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

SessionSetup& guidedSetup() {
  static SessionSetup* s = [] {
    SessionConfig c;
    c.mode = Mode::kGuided;
    c.op = OperatorKind::kNone;
    c.roadmap_path = fixturePath();
    return new SessionSetup(buildSetup(c));
  }();
  return *s;
}

void expectSamePath(const planner::PlanResult& a, const planner::PlanResult& b) {
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.improved, b.improved);
  EXPECT_EQ(a.path_length, b.path_length);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].p_W, b.samples[i].p_W) << "sample " << i;
    ASSERT_EQ(a.samples[i].phi, b.samples[i].phi) << "sample " << i;
    ASSERT_EQ(a.samples[i].alpha_tip, b.samples[i].alpha_tip) << "sample " << i;
  }
}

TEST(PlanImprover, GivesWhatPlanGivesOnceAndForItsPathOnly) {
  const SessionSetup& s = guidedSetup();
  ASSERT_TRUE(s.models.planner);
  const planner::Planner& p = *s.models.planner;
  // The sessions' planner: post-processing on, weighted A* for the first stage (issue 20).
  ASSERT_TRUE(p.options().post_process);
  EXPECT_EQ(p.options().heuristic_weight, planner::kGuidanceHeuristicWeight);
  AsyncPlanImprover async(s.models.planner);
  InlinePlanImprover inl(s.models.planner);
  int improved = 0, found = 0;
  for (std::size_t k = 0; k < s.models.targets_W.size(); k += 3) {
    const std::uint32_t v = static_cast<std::uint32_t>((k * 7919) % p.roadmap().numVertices());
    const planner::Configuration cfg = p.vertexConfiguration(v);
    const planner::PlanResult full = p.plan(cfg, s.models.targets_W[k]);
    const planner::PlanResult raw = p.planRaw(cfg, s.models.targets_W[k]);
    EXPECT_FALSE(raw.improved);
    if (full.status != planner::PlanStatus::kFound) continue;
    ++found;
    improved += full.improved ? 1 : 0;
    const std::uint64_t id = 10 + k;
    async.submit(id, raw);
    ASSERT_TRUE(async.waitIdle(id));
    std::optional<planner::PlanResult> a = async.take(id);
    ASSERT_TRUE(a.has_value());
    expectSamePath(*a, full);
    EXPECT_FALSE(async.take(id).has_value()) << "a result is taken once";
    inl.submit(id, raw);
    std::optional<planner::PlanResult> b = inl.take(id);
    ASSERT_TRUE(b.has_value());
    expectSamePath(*b, full);
    // A result for an older path is dropped, not handed to the newer one.
    async.submit(id, raw);
    ASSERT_TRUE(async.waitIdle(id));
    EXPECT_FALSE(async.take(id + 1).has_value());
    EXPECT_FALSE(async.take(id).has_value());
  }
  std::printf("%d queries found a path, %d improved\n", found, improved);
  EXPECT_GT(found, 2);
  EXPECT_GT(improved, 0);
  EXPECT_EQ(async.finished(), 2 * found);
}

TEST(PlanImprover, TheEnginePublishesTheFirstStageAtOnceAndTheImprovedPathNext) {
  const SessionSetup& s = guidedSetup();
  const std::string log_path = tmpPath("improver.ctrlog");
  InlinePlanImprover imp(s.models.planner);
  planner::PlanResult full;
  {
    SessionLogWriter log(log_path, "test=plan_improver\n", 0.0);
    SessionEngine e(s.models, s.q_start, s.options, &log);
    e.setPlanImprover(&imp);
    const int ns = s.scene.robot->numSections(), nt = s.scene.robot->numTubes();
    planner::Configuration c;
    c.phi = e.robot().q().head(ns);
    c.alpha_tip = e.robot().q().tail(nt);
    c.alpha_base = e.robot().alphaBase();
    c.p_WTip = e.robot().tipW();
    full = s.models.planner->plan(c, s.models.targets_W[0]);
    ASSERT_EQ(full.status, planner::PlanStatus::kFound);
    ASSERT_TRUE(full.improved) << "the first leg's path is shortcut (docs/planner.md)";
    DeviceInput in;
    e.step(in, {ActionRequest{Action::kRequestPlan, ActionSource::kKey, -1}});
    ASSERT_EQ(e.path().id, 1u);
    EXPECT_EQ(static_cast<std::size_t>(e.path().n), full.raw_samples.size());
    e.step(in, {});
    ASSERT_EQ(e.path().id, 2u);
    EXPECT_EQ(static_cast<std::size_t>(e.path().n), full.samples.size());
    EXPECT_EQ(e.route().p_W.size(), full.samples.size());
    e.step(in, {});
    EXPECT_EQ(e.path().id, 2u) << "nothing more to publish";
  }
  const SessionLog log = readSessionLog(log_path);
  std::vector<const Event*> plans;
  for (const Event& ev : log.events) {
    if (ev.kind == EventKind::kPlan) plans.push_back(&ev);
  }
  ASSERT_EQ(plans.size(), 2u);
  EXPECT_EQ(plans[0]->tick, 0u);
  EXPECT_NE(plans[0]->text.find("stage=raw"), std::string::npos) << plans[0]->text;
  EXPECT_EQ(plans[0]->path.size(), full.raw_samples.size());
  EXPECT_EQ(plans[1]->tick, 1u);
  EXPECT_NE(plans[1]->text.find("stage=improved"), std::string::npos) << plans[1]->text;
  EXPECT_EQ(plans[1]->path.size(), full.samples.size());
  EXPECT_LT(full.path_length, full.raw_path_length);
  std::filesystem::remove(log_path);
}

}  // namespace
}  // namespace ctr::session
