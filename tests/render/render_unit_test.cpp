// Render pieces that need no GL context: embedded assets, geometry, overlay text, the image
// measure of the golden tests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ctr/render/assets.h"
#include "ctr/render/frame.h"
#include "ctr/render/image.h"
#include "ctr/render/video.h"
#include "geometry.h"

namespace ctr::render {
namespace {

std::string sourceFile(const std::string& rel) {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  std::ifstream in(std::string(src ? src : CTR_SOURCE_DIR) + "/" + rel, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RenderAssets, EveryShaderIsEmbeddedAsInTheSourceTree) {
  for (const char* name :
       {"shaders/mesh.vert", "shaders/mesh.frag", "shaders/text.vert", "shaders/text.frag"}) {
    const AssetText e = embeddedAsset(name);
    EXPECT_EQ(e.origin, "<embedded>") << name;
    EXPECT_EQ(e.text, sourceFile(std::string("assets/") + name)) << name << ": rebuild?";
    EXPECT_NE(loadAsset(name).text.find("#version 330 core"), std::string::npos) << name;
  }
  EXPECT_TRUE(embeddedAsset("shaders/none.frag").origin.empty());
  EXPECT_THROW(loadAsset("shaders/none.frag"), std::runtime_error);
}

TEST(RenderAssets, AnInstalledOrOverriddenCopyComesFirst) {
  const std::string dir = ::testing::TempDir() + "/ctr_assets";
  std::filesystem::create_directories(dir + "/shaders");
  std::ofstream(dir + "/shaders/mesh.vert") << "override";
  ::setenv("CTR_ASSETS_DIR", dir.c_str(), 1);
  const AssetText a = loadAsset("shaders/mesh.vert");
  ::unsetenv("CTR_ASSETS_DIR");
  EXPECT_EQ(a.text, "override");
  EXPECT_EQ(a.origin, dir + "/shaders/mesh.vert");
  std::filesystem::remove_all(dir);
}

TEST(RenderGeometry, TubeRingsHaveTheSegmentRadius) {
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= 10; ++i) pts.emplace_back(0.001 * i, 0.0005 * i * i * 0.1, 0);
  std::vector<TubeSegment> segs;
  for (int i = 0; i < 10; ++i) segs.push_back({i, i + 1, i < 5 ? 1e-3f : 0.5e-3f, {}});
  MeshData m;
  appendTube(m, pts, segs, 12);
  // 10 segments x 2 rings x 12, plus a disc at each end and one annulus at the step.
  EXPECT_EQ(m.vertices.size(), 10u * 2 * 12 + 3u * 2 * 12);
  EXPECT_EQ(m.indices.size() % 3, 0u);
  // Layout per segment: its two rings, then a disc (start, end) or an annulus (radius step).
  std::size_t at = 0;
  for (std::size_t k = 0; k < 10; ++k) {
    for (int r = 0; r < 2; ++r) {  // ring vertices lie at the radius from their point
      const Eigen::Vector3d c = pts[k + static_cast<std::size_t>(r)];
      for (int j = 0; j < 12; ++j, ++at) {
        const Vertex& v = m.vertices[at];
        const Eigen::Vector3d p(v.p[0], v.p[1], v.p[2]);
        EXPECT_NEAR((p - c).norm(), segs[k].radius, 1e-7) << "segment " << k;
      }
    }
    if (k == 0 || k == 5 || k == 9) at += 24;
  }
  EXPECT_EQ(at, m.vertices.size());
  for (std::uint32_t i : m.indices) EXPECT_LT(i, m.vertices.size());
}

TEST(RenderGeometry, DecimationKeepsTheShape) {
  const MeshData s = unitSphere(64, 48);
  anatomy::TriangleMesh tm;
  for (const Vertex& v : s.vertices)
    tm.vertices.emplace_back(0.02 * v.p[0], 0.02 * v.p[1], 0.02 * v.p[2]);
  for (std::size_t i = 0; i < s.indices.size(); i += 3) {
    tm.triangles.emplace_back(s.indices[i], s.indices[i + 1], s.indices[i + 2]);
  }
  const MeshData full = anatomyMesh(tm, 0), coarse = anatomyMesh(tm, 2e-3);
  EXPECT_EQ(full.indices.size(), s.indices.size());
  EXPECT_LT(coarse.indices.size(), full.indices.size() / 2);
  for (const Vertex& v : coarse.vertices) {
    EXPECT_NEAR(Eigen::Vector3d(v.p[0], v.p[1], v.p[2]).norm(), 0.02, 2e-3);
  }
}

TEST(RenderFrame, CameraNamesAndOverlayText) {
  CameraKind k{};
  EXPECT_TRUE(parseCamera("endoscope", &k));
  EXPECT_EQ(k, CameraKind::kEndoscope);
  EXPECT_FALSE(parseCamera("side", &k));
  OverlayValues v;
  v.mode = "guided";
  v.t_s = 1.5;
  v.d_col_m = 0.00123;
  v.d_sta_rad = 10 * 3.14159265358979323846 / 180;
  v.loop_hz = 1000;
  v.target = 2;
  v.targets = 13;
  v.targets_done = 2;
  const std::vector<std::string> l = overlayLines(v);
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[0], "mode guided   t 1.500 s");
  EXPECT_EQ(l[1], "d_col 1.23 mm   d_sta 10.0 deg");
  EXPECT_EQ(l[2], "IK error - mm   loop 1000 Hz");
  EXPECT_EQ(l[3], "target 3 of 13   done 2");
}

Image checker(int w, int h) {
  Image img{w, h, std::vector<std::uint8_t>(4u * w * h)};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t v = static_cast<std::uint8_t>(((x / 8 + y / 8) % 2) ? 200 : 40);
      for (int c = 0; c < 3; ++c) img.rgba[4u * (y * w + x) + c] = v;
      img.rgba[4u * (y * w + x) + 3] = 255;
    }
  }
  return img;
}

TEST(RenderImage, SsimIsOneForTheSameImageAndDropsLocally) {
  const Image a = checker(160, 120);
  const ImageComparison same = compareImages(a, a);
  EXPECT_TRUE(same.same_size);
  EXPECT_NEAR(same.ssim, 1.0, 1e-9);
  EXPECT_TRUE(std::isinf(same.psnr_db));
  EXPECT_TRUE(passes(same));
  Image b = a;  // one 12x12 patch inverted: the mean barely moves, the worst tile does
  for (int y = 50; y < 62; ++y) {
    for (int x = 70; x < 82; ++x) {
      for (int c = 0; c < 3; ++c) b.rgba[4u * (y * 160 + x) + c] ^= 0xff;
    }
  }
  const ImageComparison d = compareImages(a, b);
  EXPECT_GT(d.ssim, 0.95);
  EXPECT_LT(d.ssim_min_tile, 0.6);
  EXPECT_FALSE(passes(d));
  Image c = a;
  c.width = 80;
  EXPECT_FALSE(compareImages(a, c).same_size);
}

TEST(RenderImage, PngRoundTrip) {
  const Image a = checker(64, 48);
  const std::string path = ::testing::TempDir() + "/ctr_render_roundtrip.png";
  writePng(path, a);
  const Image b = readImage(path);
  EXPECT_EQ(b.width, 64);
  EXPECT_EQ(b.height, 48);
  EXPECT_EQ(b.rgba, a.rgba);
  std::remove(path.c_str());
  EXPECT_THROW(readImage(path), ImageFileError);
  EXPECT_THROW(writePng("/nonexistent-dir/x.png", a), ImageFileError);
}

TEST(RenderVideo, WritesAnMp4AndRefusesBadSizes) {
  const std::string path = ::testing::TempDir() + "/ctr_render_video.mp4";
  {
    VideoWriter v(path, 30, 64, 48);
    EXPECT_TRUE(v.codec() == "avc1" || v.codec() == "mp4v") << v.codec();
    for (int i = 0; i < 12; ++i) v.write(checker(64, 48));
    EXPECT_EQ(v.frames(), 12);
    EXPECT_THROW(v.write(checker(32, 48)), std::invalid_argument);
    v.close();
  }
  EXPECT_GT(std::filesystem::file_size(path), 100u);
  std::filesystem::remove(path);
  EXPECT_THROW(VideoWriter(path, 30, 63, 48), ImageFileError);  // H.264 wants even sizes
  EXPECT_THROW(VideoWriter("/nonexistent-dir/x.mp4", 30, 64, 48), ImageFileError);
}

}  // namespace
}  // namespace ctr::render
