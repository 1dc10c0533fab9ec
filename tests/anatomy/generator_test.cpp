// The procedural ventricles: deterministic, closed, and of plausible size for each preset.

#include <gtest/gtest.h>

#include <cstdio>

#include "ctr/anatomy/generator.h"

namespace ctr::anatomy {
namespace {

struct Expect {
  VentriclePreset preset;
  double vol_min_ml, vol_max_ml;  // both sides
  double ap_min_mm, ap_max_mm;    // front to back (y extent)
};

class GeneratorTest : public ::testing::TestWithParam<Expect> {};

TEST_P(GeneratorTest, ClosedPlausibleAndStable) {
  const Expect e = GetParam();
  GeneratorOptions o;
  o.preset = e.preset;
  const GeneratedVentricles g = generateVentricles(o);
  const MeshReport r = analyseMesh(g.mesh);
  const Eigen::Vector3d ext = (r.bbox_max - r.bbox_min) * 1e3;
  std::printf(
      "%s: %d vertices, %d triangles, volume %.2f mL, bbox [%.1f %.1f %.1f]..[%.1f %.1f %.1f] mm, "
      "extent %.1f x %.1f x %.1f mm, components %d, open %d, non-manifold %d\n",
      presetName(e.preset), r.vertices, r.triangles, r.volume * 1e6, r.bbox_min.x() * 1e3,
      r.bbox_min.y() * 1e3, r.bbox_min.z() * 1e3, r.bbox_max.x() * 1e3, r.bbox_max.y() * 1e3,
      r.bbox_max.z() * 1e3, ext.x(), ext.y(), ext.z(), r.components, r.open_edges,
      r.non_manifold_edges);
  EXPECT_EQ(r.open_edges, 0);
  EXPECT_EQ(r.inconsistent_edges, 0);
  EXPECT_EQ(r.components, 2);
  EXPECT_GT(r.volume * 1e6, e.vol_min_ml);
  EXPECT_LT(r.volume * 1e6, e.vol_max_ml);
  EXPECT_GT(ext.y(), e.ap_min_mm);
  EXPECT_LT(ext.y(), e.ap_max_mm);
  // Symmetric about the septum, separated by it.
  EXPECT_NEAR(r.bbox_min.x(), -r.bbox_max.x(), 1e-6);
  // Deterministic: same options, same mesh.
  const GeneratedVentricles g2 = generateVentricles(o);
  ASSERT_EQ(g2.mesh.vertices.size(), g.mesh.vertices.size());
  EXPECT_TRUE(g2.mesh.vertices == g.mesh.vertices);
  EXPECT_TRUE(g2.mesh.triangles == g.mesh.triangles);
  EXPECT_EQ(g.landmarks.floor_targets_W.size(), 13u);
  EXPECT_NEAR(g.landmarks.entry_dir_W.norm(), 1.0, 1e-9);
  EXPECT_LT(g.landmarks.entry_dir_W.y(), -0.5);  // posteriorly
}

INSTANTIATE_TEST_SUITE_P(Presets, GeneratorTest,
                         ::testing::Values(Expect{VentriclePreset::kNormal, 12, 24, 95, 115},
                                           Expect{VentriclePreset::kHydrocephalus, 85, 105, 105,
                                                  130}),
                         [](const ::testing::TestParamInfo<Expect>& p) {
                           return std::string(presetName(p.param.preset));
                         });

TEST(Generator, RejectsBadInput) {
  EXPECT_THROW(parseVentriclePreset("huge"), std::invalid_argument);
  GeneratorOptions o;
  o.voxel_size = 0.05;
  EXPECT_THROW(generateVentricles(o), std::invalid_argument);
}

}  // namespace
}  // namespace ctr::anatomy
