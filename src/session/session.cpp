#include "ctr/session/session.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "ctr/haptics/constraints.h"
#include "ctr/ik/scene_collision.h"
#include "ctr/planner/planner.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "run_summary.h"

#ifndef CTR_VERSION
#define CTR_VERSION "unknown"
#endif
#ifndef CTR_BUILD_ID
#define CTR_BUILD_ID "unknown"
#endif

namespace ctr::session {
namespace {

std::string hex(std::uint64_t v) {
  char b[19];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SessionConfigError(path + ": cannot read");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The roadmap tips (base frame) with the vertex set they index (TipIndex keeps a pointer).
struct TipsHolder {
  roadmap::VertexSet vertices;
  std::unique_ptr<roadmap::TipIndex> index;
};

void buildModels(SessionSetup& s) {
  const SessionConfig& c = s.config;
  s.options = SessionOptions{};
  s.options.mode = c.mode;
  s.options.tick = s.haptics.tick;
  s.models.problem = ik::makeSceneProblem(s.scene);
  s.models.surface = haptics::makeAnatomySurface(s.scene.anatomy);
  s.models.targets_W = s.scene.targets_W;
  s.models.planner.reset();
  s.models.tips.reset();
  if (s.roadmap) {
    planner::PlannerOptions po;
    po.threads = 1;  // deterministic, and the session's other threads keep their cores
    // Issue 20: the guidance path shortcut in joint space (every configuration checked by (7))
    // and smoothed; A*'s raw path wanders (route ratio 3.6 at the median on the fixture).
    po.post_process = true;
    // Issue 20: weighted A* for the first stage (cost <= 1.5x optimal before post-processing),
    // within its budget at 1M; the post-processed paths are as short (docs/planner.md).
    po.heuristic_weight = planner::kGuidanceHeuristicWeight;
    try {
      s.models.planner = std::make_shared<const planner::Planner>(
          s.roadmap, roadmap::sceneProblem(s.scene), s.scene.X_WB, po);
    } catch (const planner::PlannerError& e) {
      throw SessionConfigError(c.roadmap_path + ": " + e.what());
    }
    auto holder = std::make_shared<TipsHolder>();
    holder->vertices = s.roadmap->vertexSet();
    holder->index = std::make_unique<roadmap::TipIndex>(holder->vertices);
    s.models.tips = std::shared_ptr<const roadmap::TipIndex>(holder, holder->index.get());
  }
  const int ns = s.scene.robot->numSections(), nt = s.scene.robot->numTubes();
  s.q_start.resize(ns + nt);
  s.q_start.head(ns) =
      s.scene.start_phi.size() == ns ? s.scene.start_phi : Eigen::VectorXd::Zero(ns);
  s.q_start.tail(nt) =
      s.scene.start_alpha_tip.size() == nt ? s.scene.start_alpha_tip : Eigen::VectorXd::Zero(nt);
  s.op_params = drawOperator(c.seed, c.operator_index);
}

}  // namespace

std::string programVersion() { return std::string("ctrguide ") + CTR_VERSION; }
std::string buildId() { return CTR_BUILD_ID; }

SessionSetup buildSetup(const SessionConfig& config) {
  SessionSetup s;
  s.config = config;
  if (config.mode == Mode::kGuided && config.roadmap_path.empty()) {
    throw SessionConfigError(
        "--mode guided needs --roadmap FILE (build one with `ctrguide roadmap build`)");
  }
  if (!config.roadmap_path.empty() && !std::ifstream(config.roadmap_path)) {
    throw SessionConfigError(config.roadmap_path + ": cannot open roadmap file");
  }
  try {
    if (config.haptics_path.empty()) {
      s.haptics_text = std::string(haptics::defaultHapticsConfigText());
      s.haptics = haptics::defaultHapticsConfig();
    } else {
      s.haptics_text = haptics::readHapticsConfigFile(config.haptics_path);
      s.haptics = haptics::loadHapticsConfigText(s.haptics_text, config.haptics_path);
    }
  } catch (const haptics::HapticsConfigError& e) {
    throw SessionConfigError(e.what());
  }
  try {
    if (config.scene_path.empty()) {
      s.scene = scene::defaultScene();
      s.scene_text = std::string(scene::defaultSceneText());
    } else {
      s.scene_text = readText(config.scene_path);
      s.scene_base_dir = std::filesystem::absolute(config.scene_path).parent_path().string();
      s.scene = scene::loadSceneText(s.scene_text, config.scene_path, s.scene_base_dir);
    }
  } catch (const scene::SceneFileError& e) {
    throw SessionConfigError(e.what());
  }
  if (!config.roadmap_path.empty()) {
    try {
      s.roadmap = roadmap::Roadmap::open(config.roadmap_path, roadmap::sceneIdentity(s.scene),
                                         {/*verify=*/false});
    } catch (const roadmap::RoadmapFileError& e) {
      throw SessionConfigError(e.what());
    }
  }
  buildModels(s);
  return s;
}

SessionSetup buildSetup(const SessionConfig& config, const SessionSetup& shared) {
  SessionSetup s = shared;
  s.config = config;
  s.config.scene_path = shared.config.scene_path;
  s.config.roadmap_path = shared.config.roadmap_path;
  s.config.haptics_path = shared.config.haptics_path;
  s.options.mode = config.mode;
  s.op_params = drawOperator(config.seed, config.operator_index);
  return s;
}

std::string sessionHeader(const SessionSetup& s) {
  const SessionConfig& c = s.config;
  std::vector<std::pair<std::string, std::string>> k = {
      {"format", "ctrguide session log 2"},
      {"program", programVersion()},
      {"build", buildId()},
      {"deterministic", c.deterministic ? "1" : "0"},
      {"device", c.device},
      {"mode", toString(c.mode)},
      {"operator", toString(c.op)},
      {"seed", std::to_string(c.seed)},
      {"operator_index", std::to_string(c.operator_index)},
      {"seconds", num(c.seconds)},
      {"dt_s", num(s.options.dt)},
      {"scene", c.scene_path.empty() ? "<embedded default>" : c.scene_path},
      {"scene_base_dir", s.scene_base_dir},
      {"robot_hash", hex(s.scene.robot->hash())},
      {"anatomy_hash", hex(s.scene.anatomy->hash())},
      {"scene_hash", hex(s.scene.hash)},
      {"haptics", c.haptics_path.empty() ? "<embedded default>" : c.haptics_path},
      {"roadmap", c.roadmap_path},
      {"roadmap_vertices", s.roadmap ? std::to_string(s.roadmap->numVertices()) : "0"},
      {"roadmap_edges", s.roadmap ? std::to_string(s.roadmap->numEdges()) : "0"},
      {"targets", std::to_string(s.scene.targets_W.size())},
  };
  return formatHeader(k, {{"scene", s.scene_text},
                          {"haptics", s.haptics_text},
                          {"operator", formatOperator(s.op_params)}});
}

SessionConfig configFromLog(const SessionLog& log, const std::string& roadmap_override) {
  const auto need = [&](const char* key) -> const std::string& {
    const auto it = log.header.find(key);
    if (it == log.header.end()) {
      throw SessionConfigError(std::string("session log header has no '") + key + "'");
    }
    return it->second;
  };
  SessionConfig c;
  const std::string& scene = need("scene");
  c.scene_path = scene == "<embedded default>" ? "" : scene;
  const std::string& hap = need("haptics");
  c.haptics_path = hap == "<embedded default>" ? "" : hap;
  c.roadmap_path = roadmap_override.empty() ? need("roadmap") : roadmap_override;
  c.mode = need("mode") == "guided" ? Mode::kGuided : Mode::kFree;
  const std::string& op = need("operator");
  c.op = op == "guided" ? OperatorKind::kGuided
         : op == "free" ? OperatorKind::kFree
                        : OperatorKind::kNone;
  try {
    c.seed = std::stoull(need("seed"));
    c.operator_index = std::stoi(need("operator_index"));
    c.seconds = std::stod(need("seconds"));
  } catch (const std::logic_error&) {
    throw SessionConfigError("session log header: bad seed, operator_index or seconds");
  }
  c.deterministic = need("deterministic") == "1";
  c.device = need("device");
  return c;
}

LogScene sceneFromLog(const SessionLog& log) {
  // Any roadmap override: the scene needs no roadmap (and the log's may have moved).
  const SessionConfig c = configFromLog(log, "-");
  LogScene s;
  try {
    if (c.scene_path.empty()) {
      s.scene = scene::defaultScene();
      s.text = std::string(scene::defaultSceneText());
    } else {
      const auto sec = log.sections.find("scene");
      if (sec == log.sections.end()) {
        throw SessionConfigError("session log header has no '--- scene' section");
      }
      s.text = sec->second;
      const auto it = log.header.find("scene_base_dir");
      s.base_dir = it == log.header.end() ? "." : it->second;
      s.scene = scene::loadSceneText(s.text, c.scene_path, s.base_dir);
    }
  } catch (const scene::SceneFileError& e) {
    throw SessionConfigError(e.what());
  }
  const auto h = log.header.find("scene_hash");
  s.hash_matches = h == log.header.end() || h->second == hex(s.scene.hash);
  return s;
}

namespace {

// The scene and haptics texts of a log: from its header sections, so that a replay runs on what
// the session ran on even when the files have changed since.
SessionSetup setupFromLog(const SessionLog& log, const SessionConfig& c) {
  SessionSetup s;
  s.config = c;
  LogScene ls = sceneFromLog(log);
  if (!ls.hash_matches) {
    throw SessionConfigError("the log's scene (hash " + log.header.at("scene_hash") +
                             ") is not the one this program builds (hash " + hex(ls.scene.hash) +
                             "): another version of the scene or of the anatomy generator");
  }
  s.scene = std::move(ls.scene);
  s.scene_text = std::move(ls.text);
  s.scene_base_dir = std::move(ls.base_dir);
  const auto it = log.sections.find("haptics");
  if (it == log.sections.end()) {
    throw SessionConfigError("session log header has no '--- haptics' section");
  }
  try {
    s.haptics_text = it->second;
    s.haptics = haptics::loadHapticsConfigText(
        s.haptics_text, c.haptics_path.empty() ? "<embedded default>" : c.haptics_path);
  } catch (const haptics::HapticsConfigError& e) {
    throw SessionConfigError(e.what());
  }
  if (!c.roadmap_path.empty()) {
    try {
      s.roadmap = roadmap::Roadmap::open(c.roadmap_path, roadmap::sceneIdentity(s.scene),
                                         {/*verify=*/false});
    } catch (const roadmap::RoadmapFileError& e) {
      throw SessionConfigError(e.what() +
                               std::string(" (give the session's roadmap with --roadmap)"));
    }
  }
  buildModels(s);
  return s;
}

}  // namespace

RunResult runDeterministic(SessionSetup& setup, const std::string& log_path,
                           const Progress& progress) {
  std::unique_ptr<SessionLogWriter> log;
  if (!log_path.empty()) {
    log = std::make_unique<SessionLogWriter>(log_path, sessionHeader(setup), 0.0);
  }
  SessionEngine engine(setup.models, setup.q_start, setup.options, log.get());
  Operator op(setup.config.op, setup.op_params);
  const haptics::HandModel hand_model = op.hand();
  haptics::HandState hand;
  std::vector<ActionRequest> actions;
  Eigen::Vector3d x_i = Eigen::Vector3d::Zero(), v_i = Eigen::Vector3d::Zero();
  const double dt = setup.options.dt;
  const long max_ticks = static_cast<long>(std::llround(setup.config.seconds / dt));
  RunResult r;
  r.log = log_path;
  DeviceInput in;
  for (long k = 0; k < max_ticks && !engine.done(); ++k) {
    for (int i = 0; i < 3; ++i) {
      in.device.p_D[static_cast<std::size_t>(i)] = hand.x[i];
      in.device.v_D[static_cast<std::size_t>(i)] = hand.v[i];
    }
    in.device.seq = static_cast<std::uint32_t>(k);
    engine.step(in, actions);
    actions.clear();
    op.step(engine, hand, x_i, v_i, actions);
    haptics::stepHand(hand_model, hand, x_i, v_i, engine.forceD(), dt);
    if (progress && k % 1000 == 999 && !progress(engine.time(), setup.config.seconds)) {
      r.stopped = true;
      break;
    }
  }
  fillRunResult(engine, r);
  if (log) log->writeSummary(summaryText(r)), log->close();
  return r;
}

ReplayResult replayLog(const SessionLog& original, const std::string& roadmap_override,
                       const std::string& out_path, const Progress& progress) {
  const SessionConfig c = configFromLog(original, roadmap_override);
  SessionSetup setup = setupFromLog(original, c);
  std::unique_ptr<SessionLogWriter> log;
  if (!out_path.empty()) {
    log = std::make_unique<SessionLogWriter>(out_path, original.info.header_text,
                                             original.info.start_unix_s);
  }
  // Keep what the replay writes to compare it with the original as it goes.
  SessionEngine engine(setup.models, setup.q_start, setup.options, log.get());
  ReplayResult rr;
  rr.run.log = out_path;
  std::size_t ev = 0;
  std::vector<ActionRequest> actions;
  struct Div {
    const char* name;
    double max = 0;
  };
  Div div[] = {{"p_W_m"}, {"f_D_N"}, {"robot_tip_W_m"}, {"ik_tip_W_m"}, {"targets_done"}};
  const auto dist = [](const Vec3& a, const Vec3& b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
  };
  const std::size_t n = original.records.size();
  for (std::size_t k = 0; k < n; ++k) {
    const SessionRecord& o = original.records[k];
    actions.clear();
    while (ev < original.events.size() && original.events[ev].tick <= o.tick) {
      const Event& e = original.events[ev++];
      if (e.tick == o.tick && e.kind == EventKind::kAction && e.source != ActionSource::kButton) {
        // The event's code is the target of a kSelectTarget only (engine.cpp, apply()).
        actions.push_back(
            {e.action, e.source, e.action == Action::kSelectTarget ? e.code : std::int32_t{-1}});
      }
    }
    DeviceInput in;
    in.device = o.device;
    in.fault = o.fault;
    in.armed = o.armed != 0;
    in.fresh = o.fresh != 0;
    in.latency_s = o.latency_s;
    engine.step(in, actions);
    const SessionRecord& r = engine.last();
    const double d[] = {dist(r.p_W, o.p_W), dist(r.f_D, o.f_D), dist(r.robot_tip_W, o.robot_tip_W),
                        dist(r.ik_tip_W, o.ik_tip_W),
                        std::abs(static_cast<double>(r.targets_done - o.targets_done))};
    for (int i = 0; i < 5; ++i) div[i].max = std::max(div[i].max, d[i]);
    if (rr.first_diverging_tick < 0 && !sameRecord(r, o)) {
      rr.first_diverging_tick = static_cast<long>(o.tick);
    }
    if (progress && k % 1000 == 999 &&
        !progress(static_cast<double>(k + 1) * setup.options.dt, n * setup.options.dt)) {
      rr.run.stopped = true;
      break;
    }
  }
  fillRunResult(engine, rr.run);
  rr.identical = rr.first_diverging_tick < 0 && !rr.run.stopped;
  for (const Div& x : div) rr.divergence.emplace_back(x.name, x.max);
  if (log) {
    log->writeSummary(summaryText(rr.run));
    log->close();
  }
  return rr;
}

}  // namespace ctr::session
