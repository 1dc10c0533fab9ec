// The session window: GLFW (glfw_context.cpp), the renderer's 3D view blitted into the back
// buffer, Dear ImGui (Debian's libimgui-dev, its GLFW and OpenGL 3 backends) for the panels.
// Reads session::LiveChannels, pushes actions; never waits on the session.
#include "ctr/render/window.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <thread>

#include "ctr/core/units.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/protocol.h"
#include "ctr/render/image.h"
#include "ctr/render/renderer.h"
#include "ctr/render/session_frames.h"
#include "glfw_context.h"

namespace ctr::render {
namespace {

using session::Action;
using session::ActionRequest;
using session::ActionSource;

constexpr double kPlotSeconds = 10.0;

// The surgeon's keys (docs/render.md "Window"; the "keys" panel lists the same table).
struct KeyBinding {
  int key;
  const char* name;
  const char* what;
};
const KeyBinding kKeys[] = {
    {GLFW_KEY_M, "M", "switch mode (free / guided)"},
    {GLFW_KEY_P, "P", "request a plan to the current target (guided)"},
    {GLFW_KEY_N, "N", "next target (gives the current one up)"},
    {GLFW_KEY_B, "B", "previous pending target"},
    {GLFW_KEY_SPACE, "Space", "clutch (hold): the hand moves, the set-point stays"},
    {GLFW_KEY_1, "1", "camera: overview"},
    {GLFW_KEY_2, "2", "camera: tip"},
    {GLFW_KEY_3, "3", "camera: endoscope"},
    {GLFW_KEY_F12, "F12", "screenshot of the 3D view (PNG + tick)"},
    {GLFW_KEY_ESCAPE, "Esc", "end the session (the log is kept)"},
};

struct Sample {
  double t, d_col, d_sta, ik_error;
};

std::string supervisorText(std::uint32_t s) {
  std::string t;
  const auto add = [&](std::uint32_t bit, const char* name) {
    if (s & bit) t += std::string(t.empty() ? "" : ", ") + name;
  };
  add(session::kSupIkStale, "IK stale: robot holds");
  add(session::kSupIkUnsafe, "IK unsafe: robot holds");
  add(session::kSupDeviceFault, "device fault: forces off");
  add(session::kSupOffPath, "off path: guidance off");
  add(session::kSupRobotHeld, "robot held");
  return t.empty() ? "none" : t;
}

std::string statusText(std::uint32_t s) {
  std::string t;
  const auto add = [&](std::uint32_t bit, const char* name) {
    if (s & bit) t += std::string(t.empty() ? "" : ", ") + name;
  };
  add(haptics::wire::kStForcesOn, "forces on");
  add(haptics::wire::kStWatchdogTripped, "WATCHDOG TRIPPED");
  add(haptics::wire::kStOverCurrent, "OVER-CURRENT");
  add(haptics::wire::kStOverTemperature, "OVER-TEMPERATURE");
  add(haptics::wire::kStEstop, "E-STOP");
  add(haptics::wire::kStCalibrated, "calibrated");
  add(haptics::wire::kStClamped, "force clamped");
  return t.empty() ? "-" : t;
}

}  // namespace

struct SessionWindow::Impl {
  const scene::Scene& scene;
  session::LiveChannels& live;
  WindowOptions opt;
  GLFWwindow* win = nullptr;
  std::unique_ptr<Renderer> renderer;
  bool imgui = false;
  WindowStats stats;
  session::LiveSnapshot snap;
  std::vector<Eigen::Vector3d> path_W;
  std::uint64_t path_id = 0;  // the id of path_W (LivePath::id)
  std::vector<std::uint8_t> done;
  std::deque<Sample> history;
  std::vector<float> plot;
  Frame frame;
  Image shot;
  CameraKind camera;
  bool clutch = false, quit = false, want_shot = false;
  int selected = -1;
  std::string message;
  std::chrono::steady_clock::time_point last_frame{};
  std::deque<double> frame_times;  // steady seconds of the last frames (graphic rate)

  Impl(const scene::Scene& s, session::LiveChannels& l, const WindowOptions& o)
      : scene(s), live(l), opt(o), camera(o.camera) {}

  ~Impl() {
    if (imgui) {
      glfwMakeContextCurrent(win);
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
    renderer.reset();  // its GL objects, then the window
    glfwTerminate();
  }

  void send(Action a, int target = -1) {
    ActionRequest r;
    r.action = a;
    r.source = ActionSource::kUi;
    r.target = target;
    if (live.actions.push(r)) {
      ++stats.actions_sent;
    } else {
      ++stats.actions_dropped;  // the session thread drains 64 per tick: only if it stalled
      message = "action dropped: the session is not taking actions";
    }
  }

  void onKey(int key, int action) {
    if (action == GLFW_PRESS) {
      switch (key) {
        case GLFW_KEY_M:
          send(Action::kSwitchMode);
          break;
        case GLFW_KEY_P:
          send(Action::kRequestPlan);
          break;
        case GLFW_KEY_N:
          send(Action::kNextTarget);
          break;
        case GLFW_KEY_B:
          send(Action::kPreviousTarget);
          break;
        case GLFW_KEY_SPACE:
          clutch = true;
          send(Action::kClutchOn);
          break;
        case GLFW_KEY_1:
          camera = CameraKind::kOverview;
          break;
        case GLFW_KEY_2:
          camera = CameraKind::kTip;
          break;
        case GLFW_KEY_3:
          camera = CameraKind::kEndoscope;
          break;
        case GLFW_KEY_F12:
          want_shot = true;
          break;
        case GLFW_KEY_ESCAPE:
          quit = true;
          break;
        default:
          break;
      }
    } else if (action == GLFW_RELEASE && key == GLFW_KEY_SPACE && clutch) {
      clutch = false;
      send(Action::kClutchOff);
    }
  }

  static void keyCallback(GLFWwindow* w, int key, int scancode, int action, int mods) {
    ImGui_ImplGlfw_KeyCallback(w, key, scancode, action, mods);  // ImGui's own state first
    auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
    if (self && !ImGui::GetIO().WantTextInput) self->onKey(key, action);
  }

  void open() {
    std::string why;
    std::unique_ptr<GlfwContext> ctx =
        createWindowContext(opt.width, opt.height, "ctrguide session", &why);
    if (!ctx) throw RenderUnavailable(why);
    win = ctx->window();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(win, &fw, &fh);
    RendererOptions ro;
    ro.width = std::max(16, fw - opt.panel_width);
    ro.height = std::max(16, fh);
    ro.samples = opt.samples;
    renderer = std::make_unique<Renderer>(std::move(ctx), ro);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working directory
    ImGui::StyleColorsDark();
    // Our key callback forwards to ImGui's: install the backend without its callbacks' key
    // handler, then both (the backend's char/mouse callbacks stay).
    ImGui_ImplGlfw_InitForOpenGL(win, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    imgui = true;
    glfwSetWindowUserPointer(win, this);
    glfwSetKeyCallback(win, keyCallback);
    done.assign(scene.targets_W.size(), 0);
    // The anatomy's upload (about a second on llvmpipe) before the session starts, not in its
    // first frame: frames run on the supervising thread.
    frame.scene = &scene;
    renderer->present(frame, 0, 0);
  }

  void readLive() {
    session::LiveSnapshot s;
    if (live.state.tryLoad(s) && s.valid) snap = s;  // a write in progress: last frame's value
    if (live.path.update()) {
      const session::LivePath& p = live.path.front();
      path_id = p.id;
      path_W.clear();
      for (int i = 0; i < p.n; ++i) {
        const auto& q = p.p_W[static_cast<std::size_t>(i)];
        path_W.emplace_back(q[0], q[1], q[2]);
      }
    }
    for (std::size_t i = 0; i < done.size() && i < 64; ++i) {
      done[i] = (snap.targets_done_mask >> i) & 1u;
    }
    if (!snap.valid) return;
    const session::SessionRecord& r = snap.record;
    if (history.empty() || r.t_s > history.back().t) {
      history.push_back({r.t_s, r.robot_d_col, r.robot_d_sta, r.ik_error});
    }
    while (!history.empty() && history.front().t < r.t_s - kPlotSeconds) history.pop_front();
  }

  void plotOf(const char* label, double Sample::*field, double scale, double threshold,
              const char* unit) {
    plot.clear();
    float lo = 0, hi = 0;
    for (const Sample& s : history) {
      const auto v = static_cast<float>(s.*field * scale);
      plot.push_back(v);
      lo = plot.size() == 1 ? v : std::min(lo, v);
      hi = plot.size() == 1 ? v : std::max(hi, v);
    }
    if (threshold >= 0) {
      lo = std::min(lo, static_cast<float>(threshold * scale));
      hi = std::max(hi, static_cast<float>(threshold * scale));
    }
    if (hi - lo < 1e-6f) hi = lo + 1.0f;
    char overlay[96];
    const double now = history.empty() ? std::nan("") : history.back().*field * scale;
    std::snprintf(overlay, sizeof overlay, "%.3f %s%s", now, unit,
                  threshold >= 0 ? (now < threshold * scale ? "  BELOW THRESHOLD" : "") : "");
    ImGui::PlotLines(label, plot.data(), static_cast<int>(plot.size()), 0, overlay, lo, hi,
                     ImVec2(0, 60));
  }

  void panels(int view_w, int fh, double frame_ms) {
    ImGui::SetNextWindowPos(ImVec2(static_cast<float>(view_w), 0));
    ImGui::SetNextWindowSize(ImVec2(static_cast<float>(opt.panel_width), static_cast<float>(fh)));
    ImGui::Begin("ctrguide", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoSavedSettings);
    const session::SessionRecord& r = snap.record;
    const scene::Thresholds& th = scene.thresholds;
    const bool breach_col = snap.valid && r.robot_d_col < th.d_col;
    const bool breach_sta = snap.valid && r.robot_d_sta < th.d_sta;
    const bool ik_unsafe =
        snap.valid && (r.supervisor & (session::kSupIkUnsafe | session::kSupIkStale));
    if (breach_col || breach_sta || ik_unsafe) {
      ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 70, 60, 255));
      ImGui::TextWrapped("BREACH: %s%s%s", breach_col ? "d_col below threshold  " : "",
                         breach_sta ? "d_sta below threshold  " : "",
                         ik_unsafe ? "IK output unsafe/stale: robot holds" : "");
      ImGui::PopStyleColor();
    }
    if (ImGui::CollapsingHeader("device", ImGuiTreeNodeFlags_DefaultOpen)) {
      const bool fault = r.fault != 0 || !r.armed;
      if (fault) ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 90, 60, 255));
      ImGui::Text("%s, %s; fault: %s", r.armed ? "armed" : "NOT ARMED",
                  r.fresh ? "state fresh" : "STATE STALE",
                  haptics::toString(static_cast<haptics::DeviceFault>(r.fault)));
      if (fault) ImGui::PopStyleColor();
      ImGui::TextWrapped("status: %s", statusText(r.device.status).c_str());
      ImGui::TextWrapped("supervisor: %s", supervisorText(r.supervisor).c_str());
      ImGui::Text("faults %d, re-arms %d, ticks lost %llu, late %llu", snap.faults,
                  std::max(0, snap.arms - 1), static_cast<unsigned long long>(snap.ticks_lost),
                  static_cast<unsigned long long>(snap.session_late));
      ImGui::Text("wake-up latency %.0f us, IK age %.1f ms", r.latency_s * 1e6, r.ik_age_s * 1e3);
      if (snap.ended) ImGui::TextColored(ImVec4(1, 0.6f, 0.2f, 1), "session ended");
    }
    if (ImGui::CollapsingHeader("mode", ImGuiTreeNodeFlags_DefaultOpen)) {
      ImGui::Text("%s%s   t = %.1f s", r.mode == 1 ? "GUIDED" : "FREE", clutch ? " (clutch)" : "",
                  r.t_s);
      ImGui::SameLine();
      if (ImGui::Button("switch (M)")) send(Action::kSwitchMode);
      ImGui::Text("path: %s", r.path_id != 0 ? "published" : "none");
    }
    if (ImGui::CollapsingHeader("targets", ImGuiTreeNodeFlags_DefaultOpen)) {
      ImGui::Text("%d of %d reached, %d given up", r.targets_done, snap.targets, snap.given_up);
      ImGui::BeginChild("target list", ImVec2(0, 110), true);
      for (int i = 0; i < static_cast<int>(scene.targets_W.size()); ++i) {
        const bool is_done = i < static_cast<int>(done.size()) && done[static_cast<std::size_t>(i)];
        char label[64];
        std::snprintf(label, sizeof label, "%d %s", i + 1,
                      is_done ? "done" : (i == r.target ? "current" : "pending"));
        if (ImGui::Selectable(label, selected == i || (selected < 0 && i == r.target))) {
          selected = i;
        }
      }
      ImGui::EndChild();
      if (ImGui::Button("select") && selected >= 0) send(Action::kSelectTarget, selected);
      ImGui::SameLine();
      if (ImGui::Button("plan (P)")) {
        if (selected >= 0 && selected != r.target) send(Action::kSelectTarget, selected);
        send(Action::kRequestPlan);
      }
      ImGui::SameLine();
      if (ImGui::Button("next (N)")) send(Action::kNextTarget);
    }
    if (ImGui::CollapsingHeader("gauges (10 s)", ImGuiTreeNodeFlags_DefaultOpen)) {
      plotOf("d_col", &Sample::d_col, 1e3, th.d_col, "mm");
      plotOf("d_sta", &Sample::d_sta, core::kRadToDeg, th.d_sta, "deg");
      plotOf("IK error", &Sample::ik_error, 1e3, -1, "mm");
    }
    if (ImGui::CollapsingHeader("rates", ImGuiTreeNodeFlags_DefaultOpen)) {
      double fps = 0;
      if (frame_times.size() >= 2) {
        fps = static_cast<double>(frame_times.size() - 1) /
              (frame_times.back() - frame_times.front());
      }
      ImGui::Text("haptic loop %.0f Hz   graphics %.1f fps (%.1f ms)", snap.loop_hz, fps, frame_ms);
    }
    if (ImGui::CollapsingHeader("keys", ImGuiTreeNodeFlags_DefaultOpen)) {
      for (const KeyBinding& k : kKeys) ImGui::BulletText("%-6s %s", k.name, k.what);
    }
    if (!message.empty()) ImGui::TextWrapped("%s", message.c_str());
    ImGui::End();
  }

  void screenshot(int view_h) {
    want_shot = false;
    renderer->readDefaultFramebuffer(0, 0, renderer->options().width, view_h, shot);
    const session::SessionRecord& r = snap.record;
    char name[64];
    std::snprintf(name, sizeof name, "screenshot-%06llu.png",
                  static_cast<unsigned long long>(r.tick));
    try {
      std::filesystem::create_directories(opt.screenshot_dir);
      const std::string path = (std::filesystem::path(opt.screenshot_dir) / name).string();
      writePng(path, shot);
      // The sidecar names the tick shown: `ctrguide replay LOG --at T --png` draws the same.
      std::ofstream side(path + ".txt");
      char t[64];
      std::snprintf(t, sizeof t, "%.17g", r.t_s);
      side << "tick = " << r.tick << "\nt_s = " << t << "\ncamera = " << toString(camera)
           << "\nsize = " << shot.width << "x" << shot.height << "\nsamples = " << opt.samples
           << "\n";
      std::printf("screenshot: %s tick %llu t_s %s\n", path.c_str(),
                  static_cast<unsigned long long>(r.tick), t);
      std::fflush(stdout);
      ++stats.screenshots;
      message = "screenshot " + path;
    } catch (const std::exception& e) {
      message = std::string("screenshot failed: ") + e.what();
    }
  }

  bool step() {
    const auto t0 = std::chrono::steady_clock::now();
    glfwPollEvents();
    if (quit || glfwWindowShouldClose(win)) return false;
    readLive();
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(win, &fw, &fh);
    const int view_w = std::max(16, fw - opt.panel_width), view_h = std::max(16, fh);
    renderer->resize(view_w, view_h);

    renderer->clearDefaultFramebuffer(fw, fh);
    if (snap.valid) {
      recordFrame(scene, snap.record, path_W, done, snap.record_hz, opt.R_WD, camera, frame);
      renderer->present(frame, 0, 0);
      // The path and the snapshot come through two channels: a screenshot waits for a frame
      // where they belong together (the same picture as replay draws from the log).
      const bool consistent = snap.record.path_id == 0 || snap.record.path_id == path_id;
      if (want_shot && consistent) screenshot(view_h);
    }
    const double last_ms = stats.frame_ms.empty() ? 0 : stats.frame_ms.back();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    panels(view_w, fh, last_ms);
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    glfwSwapBuffers(win);

    const auto t1 = std::chrono::steady_clock::now();
    stats.frame_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    frame_times.push_back(std::chrono::duration<double>(t1.time_since_epoch()).count());
    while (frame_times.size() > 2 && frame_times.back() - frame_times.front() > 1.0) {
      frame_times.pop_front();
    }
    // Pace to max_fps: sleeping here is the calling thread's supervision interval.
    if (opt.max_fps > 0) {
      const auto period = std::chrono::duration<double>(1.0 / opt.max_fps);
      const auto next =
          last_frame + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      if (next > t1) std::this_thread::sleep_until(next);
    }
    last_frame = std::chrono::steady_clock::now();
    return true;
  }
};

SessionWindow::SessionWindow(const scene::Scene& scene, session::LiveChannels& live,
                             const WindowOptions& options)
    : impl_(std::make_unique<Impl>(scene, live, options)) {
  impl_->open();
}

SessionWindow::~SessionWindow() = default;

bool SessionWindow::frame() { return impl_->step(); }
const WindowStats& SessionWindow::stats() const { return impl_->stats; }
const std::string& SessionWindow::glInfo() const { return impl_->renderer->glInfo(); }

}  // namespace ctr::render
