// d_col (1) against an exact reference: FCL point-to-mesh distance on the input triangles, the
// side from brute-force ray parity. Over thousands of seeded random robot-like shapes entering
// the generated hydrocephalic ventricle, d_col never exceeds the exact clearance of the
// continuous robot (sampled twice as densely as the shape). FCL's narrow headers stay in this file.

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "ctr/anatomy/anatomy.h"
#include "ctr/anatomy/generator.h"
#include "ctr/core/units.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

using core::kPi;

// A robot-like centre line in the base frame: three tangent-continuous circular arcs (VC pair,
// FC tube, straight ZC tube) sampled every `step` of arc length (and at the arc junctions).
struct Shape {
  std::vector<Eigen::Vector3d> p;
  std::vector<double> s, r;
};

Shape randomShape(std::mt19937& rng, double step) {
  std::uniform_real_distribution<double> u(0, 1);
  const double L[3] = {66.47e-3 * u(rng), 66.70e-3 * u(rng), 12.65e-3 * u(rng)};
  const double k[3] = {52.2 * u(rng), 52.63 * u(rng), 0.0};
  const double th[3] = {2 * kPi * u(rng), 2 * kPi * u(rng), 0.0};
  const double rad[3] = {1.25e-3, 0.7e-3, 0.4e-3};
  Shape out;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  out.p.push_back(p);
  out.s.push_back(0);
  out.r.push_back(rad[0]);
  double s = 0;
  for (int a = 0; a < 3; ++a) {
    const int n = static_cast<int>(std::ceil(L[a] / step - 1e-9));
    if (n == 0) continue;
    const double h = L[a] / n;
    // bend about the axis (cos th, sin th, 0) of the current frame
    const Eigen::Vector3d axis = R * Eigen::Vector3d(std::cos(th[a]), std::sin(th[a]), 0);
    for (int i = 0; i < n; ++i) {
      const double ang = k[a] * h;
      const Eigen::Vector3d t = R.col(2);
      Eigen::Vector3d dp;
      if (ang < 1e-12) {
        dp = t * h;
      } else {
        const Eigen::Vector3d nrm = axis.cross(t);  // towards the centre of curvature
        dp = t * (std::sin(ang) / k[a]) + nrm * ((1 - std::cos(ang)) / k[a]);
      }
      p += dp;
      R = Eigen::AngleAxisd(ang, axis).toRotationMatrix() * R;
      s += h;
      out.p.push_back(p);
      out.s.push_back(s);
      out.r.push_back(rad[a]);
    }
  }
  return out;
}

// Exact point-to-mesh distance by FCL (a tiny sphere against the triangle BVH: distance only,
// FCL's signed depths on meshes are not used). The denser copy of a shape for the continuous
// reference comes from replaying the same random draws with a smaller step.
struct Reference {
  fcl::CollisionObjectd* mesh_obj;
  const TriangleMesh* mesh;
  double pointDistance(const Eigen::Vector3d& p) const {
    auto sphere = std::make_shared<fcl::Sphered>(1e-12);
    fcl::CollisionObjectd obj(sphere, fcl::Transform3d(Eigen::Translation3d(p)));
    fcl::DistanceRequestd req;
    fcl::DistanceResultd res;
    fcl::distance(&obj, mesh_obj, req, res);
    return res.min_distance;
  }
};

class CollisionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GeneratorOptions g;
    g.voxel_size = 2e-3;
    gen_ = new GeneratedVentricles(generateVentricles(g));
    std::vector<MeshSpec> m;
    m.push_back({"ventricles", gen_->mesh, MeshRole::kCavityWall});
    anatomy_ = new Anatomy(std::move(m));
    model_ = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> v(anatomy_->mesh(0).vertices.begin(),
                                 anatomy_->mesh(0).vertices.end());
    std::vector<fcl::Triangle> t;
    for (const auto& tri : anatomy_->mesh(0).triangles) t.emplace_back(tri[0], tri[1], tri[2]);
    model_->beginModel();
    model_->addSubModel(v, t);
    model_->endModel();
    obj_ = new fcl::CollisionObjectd(model_);
  }
  static void TearDownTestSuite() {
    delete obj_;
    delete anatomy_;
    delete gen_;
    model_.reset();
  }
  static Eigen::Isometry3d randomBase(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1, 1);
    Eigen::Vector3d dir =
        gen_->landmarks.entry_dir_W + 0.35 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    dir.normalize();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir).toRotationMatrix() *
        Eigen::AngleAxisd(kPi * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X.translation() = gen_->landmarks.entry_W + 2e-3 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    return X;
  }
  static GeneratedVentricles* gen_;
  static Anatomy* anatomy_;
  static std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> model_;
  static fcl::CollisionObjectd* obj_;
};
GeneratedVentricles* CollisionTest::gen_ = nullptr;
Anatomy* CollisionTest::anatomy_ = nullptr;
std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> CollisionTest::model_;
fcl::CollisionObjectd* CollisionTest::obj_ = nullptr;

TEST_F(CollisionTest, NeverMoreOptimisticThanExactClearance) {
  const std::uint32_t seed = test::testSeed(424242);
  const char* env = std::getenv("CTR_DCOL_SHAPES");
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  const int default_shapes = 300;  // sanitizer builds: the same checks, fewer shapes
#else
  const int default_shapes = 2000;
#endif
  const int shapes = env != nullptr ? std::atoi(env) : default_shapes;
  std::printf("seed %u (CTR_TEST_SEED overrides), %d shapes (CTR_DCOL_SHAPES)\n", seed, shapes);
  std::mt19937 rng(seed);
  const Reference ref{obj_, &anatomy_->mesh(0)};
  const double arc = 1e-3;
  const int dense = 2;
  CollisionOptions opt;
  opt.arc_step = arc;
  int collided = 0, clear = 0;
  double worst_gap = 1e300;  // min over shapes of exact - d_col (must stay >= 0)
  for (int n = 0; n < shapes; ++n) {
    const Eigen::Isometry3d X = randomBase(rng);
    const std::mt19937 state = rng;
    const Shape shape = randomShape(rng, arc);
    std::mt19937 replay = state;
    const Shape fine = randomShape(replay, arc / dense);
    const double d = anatomy_->collisionDistance(X, shape.p.data(), shape.r.data(),
                                                 static_cast<int>(shape.p.size()), opt);
    // Exact clearance of the continuous robot at the fine samples. The side is carried along
    // the curve and re-established by ray parity wherever the curve comes near the wall.
    double exact = 1e300, prev_dist = 0;
    bool in = true;
    for (std::size_t i = 0; i < fine.p.size(); ++i) {
      const Eigen::Vector3d p = X * fine.p[i];
      const double dist = ref.pointDistance(p);
      if (i == 0 || std::min(dist, prev_dist) < 0.5e-3) in = test::bruteInside(*ref.mesh, p);
      prev_dist = dist;
      // radius of the continuous robot on (s_{i-1}, s_i] is that of sample i (never larger
      // than at the coarse sample nearest to it: radii shrink distally)
      exact = std::min(exact, (in ? dist : -dist) - fine.r[i]);
    }
    worst_gap = std::min(worst_gap, exact - d);
    ASSERT_LE(d, exact) << "shape " << n;
    (exact < 0 ? collided : clear) += 1;
  }
  std::printf("%d shapes collide, %d are clear; smallest exact - d_col = %.3f mm\n", collided,
              clear, worst_gap * 1e3);
  EXPECT_GT(clear, shapes / 50);
  EXPECT_GT(collided, shapes / 50);
}

TEST_F(CollisionTest, PrunedEqualsPlainSumAndEarlyExitAgrees) {
  std::mt19937 rng(test::testSeed(99));
  CollisionOptions opt;
  const double margin =
      collisionMargin(MarginRule::kGuaranteed, opt.arc_step, anatomy_->latticeStep());
  for (int n = 0; n < 300; ++n) {
    const Eigen::Isometry3d X = randomBase(rng);
    const Shape shape = randomShape(rng, opt.arc_step);
    const int np = static_cast<int>(shape.p.size());
    double plain = 1e300;
    for (int i = 0; i < np; ++i) {
      const Eigen::Vector3d p = X * shape.p[static_cast<std::size_t>(i)];
      plain = std::min(plain,
                       anatomy_->signedDistance(p) - margin - shape.r[static_cast<std::size_t>(i)]);
    }
    const double d = anatomy_->collisionDistance(X, shape.p.data(), shape.r.data(), np, opt);
    ASSERT_NEAR(d, plain, 1e-12) << "shape " << n;
    for (double thr : {-1e-3, 0.0, 1e-3, 3e-3}) {
      CollisionOptions e = opt;
      e.early_exit_below = thr;
      const double de = anatomy_->collisionDistance(X, shape.p.data(), shape.r.data(), np, e);
      ASSERT_EQ(de < thr, d < thr) << "shape " << n << " thr " << thr;
      if (d >= thr) {
        ASSERT_NEAR(de, d, 1e-12);
      }
    }
    CollisionOptions paper = opt;
    paper.margin = MarginRule::kPaper;
    const double dp = anatomy_->collisionDistance(X, shape.p.data(), shape.r.data(), np, paper);
    ASSERT_NEAR(dp - d,
                margin - collisionMargin(MarginRule::kPaper, opt.arc_step, anatomy_->latticeStep()),
                1e-12);
  }
}

TEST(Collision, ForbiddenStructureAndOutsidePoints) {
  std::vector<MeshSpec> m;
  m.push_back({"cavity", test::icosphere(0.03, 3), MeshRole::kCavityWall});
  m.push_back({"septum", test::icosphere(0.005, 2), MeshRole::kForbiddenStructure});
  const Anatomy a(std::move(m));
  const double r = 1e-3;
  CollisionOptions opt;
  const double margin = collisionMargin(opt.margin, opt.arc_step, a.latticeStep());
  auto one = [&](const Eigen::Vector3d& p) {
    return a.collisionDistance(Eigen::Isometry3d::Identity(), &p, &r, 1, opt);
  };
  EXPECT_GT(one(Eigen::Vector3d(0.015, 0, 0)), 0);              // free
  EXPECT_LE(one(Eigen::Vector3d(0.002, 0, 0)), -(r + margin));  // inside the forbidden sphere
  EXPECT_LE(one(Eigen::Vector3d(0.04, 0, 0)), -(r + margin));   // outside the cavity
  EXPECT_LE(one(Eigen::Vector3d(0.5, 0, 0)), -(r + margin));    // far outside (off the grid)
  EXPECT_FALSE(a.inside(Eigen::Vector3d(0.002, 0, 0)));
  EXPECT_TRUE(a.inside(Eigen::Vector3d(0.015, 0.001, 0)));
  EXPECT_NEAR(a.surfaceDistance(Eigen::Vector3d(0.015, 0, 0), 1), 0.010, 2e-4);
}

}  // namespace
}  // namespace ctr::anatomy
