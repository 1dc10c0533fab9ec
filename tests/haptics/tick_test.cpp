// The tick: mapping and clutch, the two constraints, saturation, and the proof that a tick (and
// the loop's whole tickOnce) allocates nothing: operator new is counted during ticks
// (tests/support/counting_new.h, included first). Also the loop's deadline schedule and
// histograms, on a simulated clock.
#include "../support/counting_new.h"

#include <gtest/gtest.h>

#include <random>

#include "../support/temp_dir.h"
#include "ctr/haptics/constraints.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/tick.h"
#include "test_seed.h"

using namespace ctr::haptics;
using Eigen::Vector3d;

namespace {
std::unique_ptr<GuidancePath> straightPath(int samples, const Vector3d& a, const Vector3d& b) {
  auto p = std::make_unique<GuidancePath>();
  p->id = 1;
  p->n = samples;
  p->approaching = 1;
  for (int i = 0; i < samples; ++i) {
    const Vector3d q = a + (b - a) * (static_cast<double>(i) / (samples - 1));
    p->p_W[i] = {q.x(), q.y(), q.z()};
  }
  return p;
}

std::unique_ptr<GuidancePath> wigglyPath(int samples, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1e-3);
  auto p = std::make_unique<GuidancePath>();
  p->id = 2;
  p->n = samples;
  p->approaching = 1;
  Vector3d q(0, 0, 0);
  for (int i = 0; i < samples; ++i) {
    q += Vector3d(n(rng), n(rng), n(rng) + 5e-5);
    p->p_W[i] = {q.x(), q.y(), q.z()};
  }
  return p;
}
}  // namespace

TEST(Constraints, ClosestPointMatchesDenseSampling) {
  auto path = wigglyPath(200, hapticsTestSeed(3));
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 5e-3);
  for (int it = 0; it < 50; ++it) {
    const Vector3d p(n(rng), n(rng), n(rng) + 5e-3);
    const PathHit hit = closestPointOnPath(*path, p);
    double best = 1e9;
    for (int i = 0; i + 1 < path->n; ++i) {
      const Vector3d a = Eigen::Map<const Vector3d>(path->p_W[i].data());
      const Vector3d b = Eigen::Map<const Vector3d>(path->p_W[i + 1].data());
      for (int k = 0; k <= 1000; ++k)
        best = std::min(best, (p - (a + (b - a) * (k / 1000.0))).norm());
    }
    EXPECT_LE(hit.distance, best + 1e-12);
    EXPECT_NEAR(hit.distance, best, 1e-5);
    EXPECT_NEAR((hit.point_W - p).norm(), hit.distance, 1e-12);
  }
}

TEST(Constraints, PathIndexAgreesWithTheReference) {
  auto path = wigglyPath(1001, 8);
  PathIndex index;
  EXPECT_TRUE(index.update(*path));
  EXPECT_FALSE(index.update(*path));
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 5e-3);
  for (int it = 0; it < 200; ++it) {
    const Vector3d p(n(rng), n(rng), n(rng) + 5e-3);
    const PathHit a = closestPointOnPath(*path, p), b = index.closest(p);
    ASSERT_NEAR(a.distance, b.distance, 1e-12);
    ASSERT_NEAR((a.point_W - b.point_W).norm(), 0.0, 1e-12);
  }
  path->id = 3;  // a new path is picked up
  path->p_W[0] = {1, 1, 1};
  EXPECT_TRUE(index.update(*path));
}

TEST(Constraints, SphereCavity) {
  SphereCavity s(Vector3d(1, 0, 0), 0.01);
  auto h = s.nearest(Vector3d(1.004, 0, 0));
  EXPECT_NEAR(h.distance, 0.006, 1e-12);
  EXPECT_FALSE(h.penetrated);
  EXPECT_NEAR(h.permitted_W.x(), -1, 1e-12);
  EXPECT_TRUE(s.nearest(Vector3d(1.02, 0, 0)).penetrated);
}

TEST(Tick, MappingScalesAndClutchHoldsTheSetPoint) {
  TickConfig cfg;
  cfg.mapping.scale = 0.5;
  cfg.mapping.offset_W = Vector3d(0.1, 0, 0);
  HapticTick tick(cfg, nullptr);
  TickInput in;
  TickOutput out;
  in.p_D = Vector3d(0.02, 0, 0);
  tick.step(in, out);
  EXPECT_NEAR(out.p_W.x(), 0.11, 1e-12);
  in.buttons = cfg.clutch_button;  // clutch: the hand moves, the set-point does not
  tick.step(in, out);
  in.p_D = Vector3d(0.06, 0.01, 0);
  tick.step(in, out);
  EXPECT_NEAR(out.p_W.x(), 0.11, 1e-12);
  EXPECT_TRUE(out.mode & kModeClutch);
  in.buttons = 0;  // release: no jump, then the mapping resumes from there
  tick.step(in, out);
  EXPECT_NEAR(out.p_W.x(), 0.11, 1e-12);
  EXPECT_NEAR(out.p_W.y(), 0.0, 1e-12);
  in.p_D = Vector3d(0.08, 0.01, 0);
  tick.step(in, out);
  EXPECT_NEAR(out.p_W.x(), 0.12, 1e-12);
}

TEST(Tick, GuidanceResistsLeavingThePathAndIsFreeTowardsIt) {
  TickConfig cfg;
  cfg.mapping.scale = 1.0;
  cfg.arm_ramp_s = 0;
  HapticTick tick(cfg, nullptr);
  auto path = straightPath(100, Vector3d(0, 0, 0), Vector3d(0, 0, 0.1));
  TickInput in;
  in.path = path.get();
  in.armed = true;
  TickOutput out;
  // Start 5 mm off the path in x; move further away: resisted.
  Vector3d p(0.005, 0, 0.05);
  for (int i = 0; i < 300; ++i) {
    p.x() += 2e-5;
    in.p_D = p;
    in.t_s = i * 1e-3;
    tick.step(in, out);
  }
  EXPECT_TRUE(out.mode & kModeGuidance);
  EXPECT_LT(out.f_D.x(), -0.5 * cfg.gvf.f_c);
  // Now move straight back towards the path: free.
  for (int i = 0; i < 300; ++i) {
    p.x() -= 2e-5;
    in.p_D = p;
    tick.step(in, out);
  }
  EXPECT_NEAR(out.f_D.norm(), 0.0, 1e-12);
  // In collision (IK says d_col < 0): no guidance.
  IkSnapshot ik;
  ik.seq = 1;
  ik.d_col = -1e-4;
  in.ik = &ik;
  p.x() += 1e-3;
  in.p_D = p;
  tick.step(in, out);
  EXPECT_FALSE(out.mode & kModeGuidance);
  EXPECT_EQ(out.f_D.norm(), 0.0);
}

TEST(Tick, ForbiddenRegionResistsTheWallAndSaturates) {
  TickConfig cfg;
  cfg.mapping.scale = 1.0;
  cfg.arm_ramp_s = 0;
  cfg.force_limit = 1.5;
  auto sphere = std::make_shared<SphereCavity>(Vector3d::Zero(), 0.02);
  HapticTick tick(cfg, sphere);
  TickInput in;
  in.armed = true;
  TickOutput out;
  Vector3d p(0.0185, 0, 0);  // 1.5 mm from the wall
  for (int i = 0; i < 200; ++i) {
    p.x() += 1e-5;  // towards the wall
    in.p_D = p;
    tick.step(in, out);
  }
  EXPECT_TRUE(out.mode & kModeForbidden);
  EXPECT_LT(out.f_D.x(), -1.0);
  EXPECT_LE(out.f_D.norm(), cfg.force_limit + 1e-12);
  // Not armed: the same tick computes, renders nothing.
  in.armed = false;
  tick.step(in, out);
  EXPECT_EQ(out.f_D.norm(), 0.0);
}

TEST(Tick, ArmRampLimitsTheForceAfterArming) {
  TickConfig cfg;
  cfg.mapping.scale = 1.0;
  cfg.arm_ramp_s = 0.2;
  auto sphere = std::make_shared<SphereCavity>(Vector3d::Zero(), 0.02);
  HapticTick tick(cfg, sphere);
  TickInput in;
  in.armed = true;
  TickOutput out;
  Vector3d p(0.0195, 0, 0);
  for (int i = 0; i < 50; ++i) {
    p.x() += 2e-5;
    in.p_D = p;
    in.t_s = i * 1e-3;
    tick.step(in, out);
    ASSERT_LE(out.f_D.norm(), cfg.force_limit * (in.t_s / 0.2) + 1e-12);
  }
}

namespace {
// A device that never touches the OS: for counting allocations inside HapticLoop::tickOnce.
class FakeDevice final : public HapticDevice {
 public:
  const char* kind() const override { return "fake"; }
  bool open() override { return true; }
  bool hello(double) override { return true; }
  bool arm(const ArmRequest&, double) override { return true; }
  bool readState(DeviceState& s) override {
    ++n_;
    s.p_D = Vector3d(0.019 + 1e-6 * (n_ % 500), 1e-3 * std::sin(n_ * 0.01), 0.05);
    s.count = n_;
    return true;
  }
  void sendForce(const Vector3d& f) override { last = f; }
  bool armed() const override { return true; }
  DeviceFault currentFault() const override { return DeviceFault::kNone; }
  void disarm() override {}
  DeviceStatus status() const override { return {}; }
  void close() override {}
  Vector3d last = Vector3d::Zero();

 private:
  std::uint64_t n_ = 0;
};
}  // namespace

TEST(Tick, AllocatesNothing) {
  TickConfig cfg;
  cfg.arm_ramp_s = 0;
  cfg.mapping.scale = 1.0;
  auto sphere = std::make_shared<SphereCavity>(Vector3d(0, 0, 0.05), 0.02);
  HapticTick tick(cfg, sphere);
  auto path = wigglyPath(1001, 9);  // 1000 segments
  path->follow = 1;
  auto channels = std::make_unique<HapticChannels>();
  channels->path.publish(*path);
  IkSnapshot ik;
  ik.seq = 3;
  ik.d_col = 1e-3;
  channels->ik.store(ik);
  FakeDevice dev;
  LoopConfig lc;
  lc.use_realtime = false;
  const std::string log = ctr::test_support::uniqueTempPath("haptics_alloc_test.ctrlog");
  HapticLoop loop(dev, tick, *channels, lc, log, "alloc test");
  // Warm up (first use of anything lazy), then count.
  for (int i = 0; i < 10; ++i) loop.tickOnce(i * 1e-3, 0);
  ctr::test_support::startCountingAllocations();
  TickInput in;
  TickOutput out;
  in.path = path.get();
  in.armed = true;
  for (int i = 0; i < 3000; ++i) {
    in.p_D = Vector3d(0.019 + 1e-6 * i, 1e-3 * std::sin(i * 0.01), 0.05);
    in.t_s = i * 1e-3;
    tick.step(in, out);
    loop.tickOnce(i * 1e-3, 0);
  }
  const long allocations = ctr::test_support::stopCountingAllocations();
  EXPECT_EQ(allocations, 0) << "operator new called during ticks";
  EXPECT_GT(out.f_D.norm() + dev.last.norm(), 0.0);  // the ticks did render something
  loop.stop();
}

TEST(Loop, HistogramQuantiles) {
  auto h = std::make_unique<Histogram>();
  for (int i = 1; i <= 1000; ++i) h->add(i);  // 1..1000 us
  EXPECT_NEAR(h->quantile(0.5), 501, 1.0);
  EXPECT_NEAR(h->quantile(0.99), 991, 1.0);
  EXPECT_EQ(h->max(), 1000);
  h->add(1e6);
  EXPECT_EQ(h->max(), 1e6);
  EXPECT_EQ(h->quantile(1.0), 1e6);
  EXPECT_EQ(h->count(), 1001u);
}
