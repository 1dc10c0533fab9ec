// Golden images (docs/render.md): off-screen pictures of fixed configurations of the default
// scene (three cameras) and of a fixed frame of a deterministic session log, against the
// references in tests/data/render/ by SSIM (mean and worst 16x16 tile). Negative checks: the
// robot moved, or another camera, fails. Regenerate the references with
// scripts/make_golden_images.sh (or CTR_RENDER_UPDATE_GOLDEN=1 with this test). Skips only when
// no OSMesa context can be made. Release suite (scene generation, a 1.5 s session).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "ctr/core/units.h"
#include "ctr/render/renderer.h"
#include "ctr/render/scene_frames.h"
#include "ctr/render/session_frames.h"
#include "ctr/scene/scene.h"
#include "ctr/session/session.h"

namespace ctr::render {
namespace {

constexpr int kWidth = 320, kHeight = 240;

std::string sourceDir() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return src ? src : CTR_SOURCE_DIR;
}
std::string goldenPath(const std::string& name) {
  return sourceDir() + "/tests/data/render/" + name + ".png";
}
bool updating() {
  const char* u = std::getenv("CTR_RENDER_UPDATE_GOLDEN");
  return u && std::string(u) == "1";
}

class RenderGolden : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string why;
    if (!offscreenAvailable(&why)) {
      skip_ = "no off-screen OpenGL (OSMesa): " + why;
      return;
    }
    scene_ = new scene::Scene(scene::defaultScene());
    RendererOptions o;
    o.width = kWidth;
    o.height = kHeight;
    renderer_ = new Renderer(o);
    std::printf("renderer: %s\n", renderer_->glInfo().c_str());
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete scene_;
    renderer_ = nullptr;
    scene_ = nullptr;
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
  }
  static Eigen::VectorXd startQ() {
    Eigen::VectorXd q(scene_->start_phi.size() + scene_->start_alpha_tip.size());
    q << scene_->start_phi, scene_->start_alpha_tip;
    return q;
  }
  static Image configuration(const Eigen::VectorXd& q, CameraKind camera) {
    ConfigurationFrameOptions o;
    o.camera = camera;
    o.target_index = 1;
    return renderer_->render(configurationFrame(*scene_, q, o));
  }
  // Compares with the reference (or writes it when updating); returns the comparison.
  static ImageComparison check(const std::string& name, const Image& img, bool expect_pass) {
    const std::string path = goldenPath(name);
    if (updating() && expect_pass) {
      writePng(path, img);
      std::printf("updated %s\n", path.c_str());
    }
    const Image ref = readImage(path);
    const ImageComparison c = compareImages(img, ref);
    std::printf("%-28s ssim %.5f  worst tile %.5f  psnr %.2f dB  max %.0f\n", name.c_str(), c.ssim,
                c.ssim_min_tile, c.psnr_db, c.max_abs);
    if (!passes(c) && expect_pass) {
      const std::string out = ::testing::TempDir() + "/ctr_render_" + name + ".png";
      writePng(out, img);
      std::printf("the render is at %s\n", out.c_str());
    }
    return c;
  }
  static std::string skip_;
  static scene::Scene* scene_;
  static Renderer* renderer_;
};
std::string RenderGolden::skip_;
scene::Scene* RenderGolden::scene_ = nullptr;
Renderer* RenderGolden::renderer_ = nullptr;

TEST_F(RenderGolden, StartConfigurationFromThreeCameras) {
  for (CameraKind k : {CameraKind::kOverview, CameraKind::kTip, CameraKind::kEndoscope}) {
    const Image img = configuration(startQ(), k);
    ASSERT_EQ(img.width, kWidth);
    ASSERT_EQ(img.height, kHeight);
    const ImageComparison c = check(std::string("start_") + toString(k), img, true);
    EXPECT_TRUE(passes(c)) << toString(k) << ": ssim " << c.ssim << ", worst tile "
                           << c.ssim_min_tile;
  }
}

TEST_F(RenderGolden, TheSameFrameTwiceIsTheSamePicture) {
  const Image a = configuration(startQ(), CameraKind::kOverview);
  const Image b = configuration(startQ(), CameraKind::kOverview);
  EXPECT_EQ(a.rgba, b.rgba);
}

// A still camera reuses its static layer (background, walls): the pictures must be the same
// pixels as drawing everything, also after the robot moved, for the overview and endoscope.
TEST_F(RenderGolden, TheStaticLayerCacheChangesNoPixel) {
  RendererOptions o;
  o.width = kWidth;
  o.height = kHeight;
  o.cache_static = false;
  Renderer plain(o);
  Eigen::VectorXd q = startQ();
  for (CameraKind k : {CameraKind::kOverview, CameraKind::kEndoscope}) {
    ConfigurationFrameOptions fo;
    fo.camera = k;
    fo.target_index = 2;
    for (int i = 0; i < 3; ++i) {  // 1st: drawn whole, 2nd: layer made, 3rd: layer reused
      q[1] += 2e-3;                // forward: the default's start is retracted
      q[5] += 0.1;
      const Frame f = configurationFrame(*scene_, q, fo);
      const Image a = renderer_->render(f), b = plain.render(f);
      EXPECT_EQ(a.rgba, b.rgba) << toString(k) << " frame " << i;
    }
  }
}

// The tolerance passes softpipe's render of the same frames (another rasteriser: worst tile
// 0.92) but not a robot 1 mm further out, a tube turned by 2 degrees, or another camera.
TEST_F(RenderGolden, AMovedRobotOrAnotherCameraFails) {
  Eigen::VectorXd q = startQ();
  q[1] += 1e-3;  // the FC section 1 mm further out (the default's start is retracted)
  for (CameraKind k : {CameraKind::kOverview, CameraKind::kTip, CameraKind::kEndoscope}) {
    const ImageComparison c =
        check(std::string("start_") + toString(k), configuration(q, k), false);
    EXPECT_FALSE(passes(c)) << toString(k) << ": a robot 1 mm further out passed (ssim " << c.ssim
                            << ", worst tile " << c.ssim_min_tile << ")";
  }
  // A tube turned by 2 degrees: the default's start is retracted (a turn shows nothing), so
  // against the same robot extended (sections 5, 20, 20 mm), rendered alike.
  Eigen::VectorXd x = startQ();
  x[0] = 5e-3;
  x[1] = 20e-3;
  x[2] = 20e-3;
  Eigen::VectorXd r = x;
  r[4] += 2 * core::kDegToRad;  // the curved FC tube turned by 2 degrees
  for (CameraKind k : {CameraKind::kOverview, CameraKind::kTip}) {
    const ImageComparison c = compareImages(configuration(r, k), configuration(x, k));
    std::printf("turned %-21s ssim %.5f  worst tile %.5f\n", toString(k), c.ssim, c.ssim_min_tile);
    EXPECT_FALSE(passes(c)) << toString(k) << ": a turned tube passed (worst tile "
                            << c.ssim_min_tile << ")";
  }
  const ImageComparison e =
      check("start_overview", configuration(startQ(), CameraKind::kEndoscope), false);
  EXPECT_FALSE(passes(e));
}

// A fixed frame of a 1.5 s deterministic guided session (fixture roadmap): robot, set-point,
// the published path, the current target, the force arrow and the overlay.
TEST_F(RenderGolden, SessionLogFrame) {
  session::SessionConfig c;
  c.mode = session::Mode::kGuided;
  c.op = session::OperatorKind::kGuided;
  c.roadmap_path = sourceDir() + "/tests/data/default-core.rmap";
  c.seed = 3;
  c.seconds = 1.5;
  session::SessionSetup setup = session::buildSetup(c);
  const std::string log_path = (std::filesystem::temp_directory_path() /
                                ("ctr_render_" + std::to_string(::getpid()) + ".ctrlog"))
                                   .string();
  session::runDeterministic(setup, log_path);
  const session::SessionLog log = session::readSessionLog(log_path);
  std::filesystem::remove(log_path);
  ASSERT_GT(log.records.size(), 1000u);
  session::LogScene ls = session::sceneFromLog(log);
  EXPECT_TRUE(ls.hash_matches);
  const scene::Scene s = std::move(ls.scene);
  SessionFrames frames(log, s);
  Frame f;
  const std::size_t k = frames.recordAt(1.2);
  frames.frame(k, CameraKind::kTip, f);
  EXPECT_NEAR(log.records[k].t_s, 1.2, 1e-9);
  EXPECT_FALSE(f.path_W.empty()) << "no published path at 1.2 s";
  EXPECT_EQ(f.targets.size(), s.targets_W.size());
  const Image img = renderer_->render(f);
  const ImageComparison cmp = check("session_tip_1.2s", img, true);
  EXPECT_TRUE(passes(cmp)) << "ssim " << cmp.ssim << ", worst tile " << cmp.ssim_min_tile;
}

}  // namespace
}  // namespace ctr::render
