// Renderer speed (issue "Pictures"): one off-screen frame of the default scene at 1280x720 on
// this machine's OSMesa (llvmpipe). Google Benchmark for means; `--percentiles` times single
// frames (render + read-back) for medians and tails while the robot moves.
//   build/release/bench/bench_render --percentiles [--frames 300]
//   build/release/bench/bench_render --decimation    (SSIM and time of decimated anatomy meshes)
//   build/release/bench/bench_render --benchmark_repetitions=3
// The video figure (60 s log to a 30 fps MP4) is `ctrguide replay LOG --video` (docs/render.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "ctr/render/renderer.h"
#include "ctr/render/scene_frames.h"
#include "ctr/scene/scene.h"

namespace ctr::render {
namespace {

const scene::Scene& defaultScene() {
  static const scene::Scene s = scene::defaultScene();
  return s;
}

double cpuSeconds() {  // this process, all threads (llvmpipe's rasteriser threads included)
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The start configuration, its tip angles swept a little per frame (the robot mesh changes).
Frame movingFrame(int i, CameraKind camera) {
  const scene::Scene& s = defaultScene();
  Eigen::VectorXd q(s.start_phi.size() + s.start_alpha_tip.size());
  q << s.start_phi, s.start_alpha_tip;
  q[s.start_phi.size()] += 0.2 * std::sin(0.05 * i);
  ConfigurationFrameOptions o;
  o.camera = camera;
  o.target_index = 1 + i % 13;
  static Frame base;
  static bool have = false;
  if (!have) {  // d_col and d_sta once: the bench times drawing, not the overlay's numbers
    base = configurationFrame(s, q, o);
    have = true;
  }
  Frame f = base;
  f.q = q;
  f.camera = camera;
  f.set_point_W = s.targets_W[static_cast<std::size_t>(i % 13)];
  f.targets.assign(s.targets_W.size(), TargetState::kPending);
  for (int k = 0; k < o.target_index - 1; ++k)
    f.targets[static_cast<std::size_t>(k)] = TargetState::kDone;
  f.targets[static_cast<std::size_t>(o.target_index - 1)] = TargetState::kCurrent;
  return f;
}

void BM_Frame1280x720(benchmark::State& state) {
  RendererOptions o;
  o.samples = static_cast<int>(state.range(0));
  o.decimate_cell = state.range(1) * 1e-4;
  Renderer r(o);
  Image img;
  int i = 0;
  for (auto _ : state) {
    r.render(movingFrame(i++, CameraKind::kOverview), img);
    benchmark::DoNotOptimize(img.rgba.data());
  }
  state.SetLabel("samples " + std::to_string(o.samples) + ", decimate " +
                 std::to_string(state.range(1) / 10.0) + " mm");
}
BENCHMARK(BM_Frame1280x720)
    ->Args({4, 0})
    ->Args({0, 0})
    ->Args({4, 15})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void percentiles(int frames) {
  std::printf(
      "| frame 1280x720, default scene (%s) | median ms | p99 ms | max ms | fps at median "
      "| CPU ms/frame (all threads) | cores busy | frames |\n|---|---|---|---|---|---|---|---|\n",
      Renderer(RendererOptions{64, 64, 0, 0, true}).glInfo().c_str());
  struct Case {
    const char* name;
    int samples;
    double cell;
    CameraKind camera;
  };
  for (const Case& c :
       {Case{"overview, 4x MSAA", 4, 0, CameraKind::kOverview},
        Case{"overview, no MSAA", 0, 0, CameraKind::kOverview},
        Case{"overview, 4x MSAA, decimated 1.5 mm", 4, 1.5e-3, CameraKind::kOverview},
        Case{"tip, 4x MSAA", 4, 0, CameraKind::kTip}, Case{"tip, no MSAA", 0, 0, CameraKind::kTip},
        Case{"endoscope, 4x MSAA", 4, 0, CameraKind::kEndoscope},
        Case{"endoscope, no MSAA", 0, 0, CameraKind::kEndoscope}}) {
    RendererOptions o;
    o.samples = c.samples;
    o.decimate_cell = c.cell;
    Renderer r(o);
    Image img;
    for (int i = 0; i < 10; ++i) r.render(movingFrame(i, c.camera), img);  // warm
    std::vector<double> t(static_cast<std::size_t>(frames));
    const double cpu0 = cpuSeconds();
    const auto w0 = std::chrono::steady_clock::now();
    for (int i = 0; i < frames; ++i) {
      const Frame f = movingFrame(i, c.camera);
      const auto a = std::chrono::steady_clock::now();
      r.render(f, img);
      t[static_cast<std::size_t>(i)] =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const double cpu_ms = (cpuSeconds() - cpu0) * 1e3 / frames;
    std::sort(t.begin(), t.end());
    const double med = t[t.size() / 2];
    std::printf("| %-36s | %6.2f | %6.2f | %6.2f | %5.1f | %6.2f | %4.2f | %d |\n", c.name, med,
                t[static_cast<std::size_t>(frames * 0.99)], t.back(), 1000.0 / med, cpu_ms,
                cpu_ms / (wall * 1e3 / frames), frames);
    std::fflush(stdout);
  }
}

// How far a decimated anatomy changes the pictures (SSIM against the full mesh) and what it saves.
void decimation(int frames) {
  std::printf(
      "| anatomy mesh | triangles | camera | ms median (4x MSAA, no cache) | ssim | worst "
      "tile |\n|---|---|---|---|---|---|\n");
  for (CameraKind k : {CameraKind::kOverview, CameraKind::kTip, CameraKind::kEndoscope}) {
    RendererOptions o;
    o.cache_static = false;
    Image ref;
    for (double cell : {0.0, 1.0e-3, 1.5e-3, 2.0e-3, 3.0e-3}) {
      o.decimate_cell = cell;
      Renderer r(o);
      Image img;
      std::vector<double> t;
      for (int i = 0; i < frames; ++i) {
        const Frame f = movingFrame(0, k);
        const auto a = std::chrono::steady_clock::now();
        r.render(f, img);
        t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a)
                        .count());
      }
      std::sort(t.begin(), t.end());
      if (cell == 0) ref = img;
      const ImageComparison c = compareImages(img, ref);
      std::printf("| %s | %ld | %s | %.1f | %.4f | %.4f |\n",
                  cell == 0 ? "as generated"
                            : (std::to_string(cell * 1e3).substr(0, 3) + " mm cells").c_str(),
                  r.anatomyTriangles(), toString(k), t[t.size() / 2], c.ssim, c.ssim_min_tile);
      std::fflush(stdout);
    }
  }
}

}  // namespace
}  // namespace ctr::render

int main(int argc, char** argv) {
  int frames = 300;
  bool pct = false, dec = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--percentiles") == 0) pct = true;
    if (std::strcmp(argv[i], "--decimation") == 0) dec = true;
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc) frames = std::atoi(argv[i + 1]);
  }
  std::string why;
  if (!ctr::render::offscreenAvailable(&why)) {
    std::fprintf(stderr, "bench_render: no off-screen OpenGL: %s\n", why.c_str());
    return 1;
  }
  if (pct) {
    ctr::render::percentiles(std::max(frames, 10));
    return 0;
  }
  if (dec) {
    ctr::render::decimation(std::max(frames / 20, 3));
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
