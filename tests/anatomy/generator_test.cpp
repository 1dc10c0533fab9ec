// The procedural ventricles: deterministic, closed, and of plausible size for each preset.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "ctr/anatomy/generator.h"

namespace ctr::anatomy {
namespace {

// Triangles per edge-connected component (union-find over shared vertex indices; the
// generator's mesh is indexed and welded by the mesher).
std::vector<int> componentTriangleCounts(const TriangleMesh& m) {
  std::vector<int> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : m.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<int, int> count;
  for (const auto& t : m.triangles) ++count[find(t[0])];
  std::vector<int> out;
  for (const auto& kv : count) out.push_back(kv.second);
  return out;
}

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

TEST(Generator, EnlargementGrowsTheCrossSections) {
  // Every half-axis grows by the factor, so the cross-sections' areas and the volume grow by
  // about its square (less: the septum plane cuts the medial side, the length grows less).
  GeneratorOptions o;  // 1 mm voxels, as the default scene
  const double v1 = analyseMesh(generateVentricles(o).mesh).volume;
  o.enlargement = 2.5;
  const GeneratedVentricles g = generateVentricles(o);
  const MeshReport r = analyseMesh(g.mesh);
  std::printf("enlargement 2.5: %.1f mL (1: %.1f mL), ratio %.2f\n", r.volume * 1e6, v1 * 1e6,
              r.volume / v1);
  EXPECT_EQ(r.open_edges, 0);
  EXPECT_EQ(r.non_manifold_edges, 0);
  // Known artifact at this enlargement (docs/anatomy.md): besides the two ventricles the mesher
  // leaves 16 closed single-voxel specks (12 triangles each) below the floor. The two largest
  // components must hold everything else.
  std::vector<int> size = componentTriangleCounts(g.mesh);
  std::sort(size.begin(), size.end(), std::greater<int>());
  ASSERT_GE(size.size(), 2u);
  EXPECT_EQ(size[0], size[1]);  // mirror images
  for (std::size_t i = 2; i < size.size(); ++i) EXPECT_LE(size[i], 12) << "component " << i;
  EXPECT_LE(r.components, 18);
  EXPECT_GT(r.volume / v1, 3.0);
  EXPECT_LT(r.volume / v1, 2.5 * 2.5 * 1.2);
  o.enlargement = 3.5;
  EXPECT_THROW(generateVentricles(o), std::invalid_argument);
}

// The default scene's anatomy: one cavity of two lobes joined at the midline through the
// septum's window, a narrowing; intact, the same preset is two separate ventricles. Checked by
// the mesh's components and by inside() on 1 mm grids of sagittal planes (an independent test
// of the field the generator meshed).
TEST(Generator, FenestratedSeptumJoinsTwoLobesThroughANarrowing) {
  GeneratorOptions o;
  o.preset = VentriclePreset::kSevereHydrocephalus;
  o.enlargement = 1.5;
  o.septum = Septum::kFenestrated;
  const GeneratedVentricles g = generateVentricles(o);
  const MeshReport r = analyseMesh(g.mesh);
  std::printf("severe-hydrocephalus 1.5 fenestrated: %.1f mL, %d components\n", r.volume * 1e6,
              r.components);
  EXPECT_EQ(r.open_edges, 0);
  EXPECT_EQ(r.non_manifold_edges, 0);
  EXPECT_EQ(r.components, 1);
  EXPECT_GT(r.volume * 1e6, 250.0);  // APP.md 1: 250-350 mL
  EXPECT_LT(r.volume * 1e6, 350.0);
  EXPECT_NEAR(r.bbox_min.x(), -r.bbox_max.x(), 1e-6);
  o.septum = Septum::kIntact;
  const MeshReport ri = analyseMesh(generateVentricles(o).mesh);
  EXPECT_GE(ri.components, 2);
  EXPECT_LT(ri.volume, r.volume);

  std::vector<MeshSpec> m;
  m.push_back({"ventricles", g.mesh, MeshRole::kCavityWall});
  const Anatomy anatomy(std::move(m), AnatomyOptions{});
  auto area = [&](double x) {  // mm^2 of the sagittal plane x inside the cavity
    int n = 0;
    for (double y = -80e-3; y <= 80e-3; y += 1e-3)
      for (double z = -40e-3; z <= 50e-3; z += 1e-3) n += anatomy.inside({x, y, z}) ? 1 : 0;
    return static_cast<double>(n);
  };
  const double mid = area(0.0), lobe = area(12e-3);
  std::printf("sagittal sections: x = 0: %.0f mm^2, x = 12 mm: %.0f mm^2\n", mid, lobe);
  EXPECT_GT(mid, 100.0);                         // open: the window
  EXPECT_LT(mid, 0.25 * lobe);                   // a narrowing
  EXPECT_NEAR(area(-12e-3), lobe, 0.02 * lobe);  // mirror images
  // Needs both sides; parsed by name.
  o.septum = Septum::kFenestrated;
  o.both_sides = false;
  EXPECT_THROW(generateVentricles(o), std::invalid_argument);
  EXPECT_EQ(parseSeptum("fenestrated"), Septum::kFenestrated);
  EXPECT_EQ(std::string(septumName(Septum::kIntact)), "intact");
  EXPECT_THROW(parseSeptum("open"), std::invalid_argument);
  EXPECT_EQ(parseVentriclePreset("severe-hydrocephalus"), VentriclePreset::kSevereHydrocephalus);
}

TEST(Generator, RejectsBadInput) {
  EXPECT_THROW(parseVentriclePreset("huge"), std::invalid_argument);
  GeneratorOptions o;
  o.voxel_size = 0.05;
  EXPECT_THROW(generateVentricles(o), std::invalid_argument);
}

}  // namespace
}  // namespace ctr::anatomy
