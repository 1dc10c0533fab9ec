// Inside/outside on a sphere (analytic) and on a closed generated ventricle (brute-force ray
// parity), including points a hair's breadth from the wall and near sharp features.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "ctr/anatomy/anatomy.h"
#include "ctr/anatomy/generator.h"
#include "test_meshes.h"

namespace ctr::anatomy {
namespace {

TEST(AnatomyInside, Sphere) {
  const double R = 0.02;
  std::vector<MeshSpec> m;
  m.push_back({"sphere", test::icosphere(R, 4), MeshRole::kCavityWall});
  const Anatomy anatomy(std::move(m));
  const std::uint32_t seed = test::testSeed(3);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3d dir(u(rng), u(rng), u(rng));
    if (dir.norm() < 1e-3) continue;
    dir.normalize();
    // radii concentrated near the wall: within +-0.5 mm, and anywhere up to 1.5 R
    const double r = i % 2 == 0 ? R + 0.5e-3 * u(rng) : 0.75 * R * (1 + u(rng));
    const Eigen::Vector3d p = r * dir;
    if (std::abs(r - R) < 5e-5) continue;  // the polyhedron lies up to ~3e-5 inside the sphere
    ASSERT_EQ(anatomy.inside(p), r < R) << "r = " << r;
    ASSERT_EQ(anatomy.signedDistance(p) > 0, r < R);
    ++checked;
  }
  EXPECT_GT(checked, 18500);
}

TEST(AnatomyInside, SharpCube) {
  // Points near edges and corners, where a nearest-vertex normal test goes wrong.
  std::vector<MeshSpec> m;
  m.push_back({"cube", test::cube(0.02), MeshRole::kCavityWall});
  AnatomyOptions o;
  o.lattice_step = 3e-3;
  const Anatomy anatomy(std::move(m), o);
  std::mt19937 rng(test::testSeed(5));
  std::uniform_real_distribution<double> u(-0.3e-3, 0.3e-3), w(0, 0.02);
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3d p(w(rng), w(rng), w(rng));
    // snap one or two coordinates near a face
    const int a = i % 3, b = (i / 3) % 3;
    p[a] = (i % 2 ? 0.02 : 0.0) + u(rng);
    if (i % 4 == 0) p[b] = (i % 8 ? 0.02 : 0.0) + u(rng);
    const bool in = (p.array() > 0).all() && (p.array() < 0.02).all();
    ASSERT_EQ(anatomy.inside(p), in) << p.transpose();
  }
}

TEST(AnatomyInside, GeneratedVentricleAgainstRayParity) {
  GeneratorOptions g;
  g.preset = VentriclePreset::kHydrocephalus;
  g.voxel_size = 2e-3;
  const TriangleMesh mesh = generateVentricles(g).mesh;
  std::vector<MeshSpec> m;
  m.push_back({"ventricles", mesh, MeshRole::kCavityWall});
  AnatomyOptions o;
  o.grid_step = 2e-3;
  const Anatomy anatomy(std::move(m), o);
  const std::uint32_t seed = test::testSeed(9);
  std::printf("seed %u (CTR_TEST_SEED overrides)\n", seed);
  std::mt19937 rng(seed);
  const Eigen::AlignedBox3d box = anatomy.bounds();
  std::uniform_real_distribution<double> ux(box.min().x(), box.max().x()),
      uy(box.min().y(), box.max().y()), uz(box.min().z(), box.max().z()), off(-1e-3, 1e-3);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(mesh.vertices.size()) - 1);
  int inside_count = 0, near = 0;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3d p;
    if (i % 2 == 0) {
      p = Eigen::Vector3d(ux(rng), uy(rng), uz(rng));
    } else {  // near the wall
      p = mesh.vertices[static_cast<std::size_t>(pick(rng))] +
          Eigen::Vector3d(off(rng), off(rng), off(rng));
      if (test::bruteDistance(mesh, p) < 1e-7) continue;
      ++near;
    }
    const bool want = test::bruteInside(mesh, p);
    inside_count += want;
    ASSERT_EQ(anatomy.inside(p), want) << p.transpose();
  }
  EXPECT_GT(inside_count, 300);
  EXPECT_GT(near, 1400);
}

}  // namespace
}  // namespace ctr::anatomy
