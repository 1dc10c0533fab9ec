// Scene files (config/scenes/*.yaml, schema in config/scenes/README.md) to validated Scenes.
// yaml-cpp stays in this file. Every problem is a std::runtime_error
// "<file>[:line]: <key>: <reason>".

#include "ctr/scene/scene.h"
#include "ctr/scene/tip_route_options.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "ctr/anatomy/generator.h"
#include "ctr/config/robot_file.h"
#include "ctr/core/fnv1a.h"

namespace ctr::scene {

namespace detail {
extern const std::string_view kDefaultSceneText;
}

namespace {

constexpr double kDeg = core::kDegToRad;

class Reader {
 public:
  Reader(std::string file, std::string base_dir)
      : file_(std::move(file)), dir_(std::move(base_dir)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& why) const {
    std::string where = file_;
    if (at.IsDefined() && at.Mark().line >= 0) where += ":" + std::to_string(at.Mark().line + 1);
    throw SceneFileError(where + ": " + (key.empty() ? "" : key + ": ") + why);
  }

  void checkKeys(const YAML::Node& map, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(map, path, "expected a map");
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      bool ok = false;
      std::string list;
      for (const char* a : allowed) {
        ok = ok || k == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!ok)
        fail(kv.first, path.empty() ? k : path + "." + k,
             "unknown key (expected one of " + list + ")");
    }
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined()) fail(n, key, "missing");
    if (!n.IsScalar()) fail(n, key, "expected a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, key, "expected a finite number");
    return v;
  }

  double positive(const YAML::Node& map, const char* name, const std::string& path,
                  double fallback) const {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) return fallback;
    const double v = number(n, path + name);
    if (!(v > 0)) fail(n, path + name, "expected a positive number");
    return v;
  }

  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined()) fail(n, key, "missing");
    if (!n.IsSequence() || n.size() != 3) fail(n, key, "expected a list of 3 numbers");
    return Eigen::Vector3d(number(n[0], key + "[0]"), number(n[1], key + "[1]"),
                           number(n[2], key + "[2]"));
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined()) fail(n, key, "missing");
    if (!n.IsScalar()) fail(n, key, "expected a string");
    return n.Scalar();
  }

  std::string resolve(const std::string& path) const {
    if (path.empty() || path[0] == '/' || dir_.empty()) return path;
    return dir_ + "/" + path;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string dir_;
};

// Generated anatomies are cached per process: building one takes seconds and every
// defaultScene() call would otherwise repeat it.
struct GeneratedEntry {
  std::shared_ptr<const anatomy::Anatomy> anatomy;
  anatomy::VentricleLandmarks landmarks;
};

GeneratedEntry generated(anatomy::VentriclePreset preset, double voxel, double enlargement,
                         anatomy::Septum septum, const anatomy::AnatomyOptions& o) {
  static std::mutex mutex;
  static std::map<std::tuple<int, double, double, int, double, double>, GeneratedEntry> cache;
  const auto key = std::make_tuple(static_cast<int>(preset), voxel, enlargement,
                                   static_cast<int>(septum), o.lattice_step, o.grid_step);
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  anatomy::GeneratorOptions g;
  g.preset = preset;
  g.voxel_size = voxel;
  g.enlargement = enlargement;
  g.septum = septum;
  anatomy::GeneratedVentricles v = anatomy::generateVentricles(g);
  std::vector<anatomy::MeshSpec> specs;
  specs.push_back({std::string("generated ") + anatomy::presetName(preset), std::move(v.mesh),
                   anatomy::MeshRole::kCavityWall});
  GeneratedEntry e{std::make_shared<const anatomy::Anatomy>(std::move(specs), o), v.landmarks};
  cache.emplace(key, e);
  return e;
}

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

}  // namespace

std::string_view defaultSceneText() { return detail::kDefaultSceneText; }

Eigen::Isometry3d basePose(const Eigen::Vector3d& p_W, const Eigen::Vector3d& z_W, double roll) {
  if (!(z_W.norm() > 0)) throw std::invalid_argument("basePose: zero direction");
  const Eigen::Vector3d z = z_W.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - z * z.z();
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX() - z * z.x();
  x.normalize();
  x = Eigen::AngleAxisd(roll, z) * x;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = z.cross(x);
  X.linear().col(2) = z;
  X.translation() = p_W;
  return X;
}

anatomy::TipRouteOptions tipRouteOptions(const Scene& s) {
  anatomy::TipRouteOptions o;
  o.clearance = s.thresholds.d_col + (s.robot ? s.robot->tube(0).outer_radius : 0.0);
  o.grid_step = 0.5e-3;
  return o;
}

anatomy::CollisionOptions collisionOptions(const Thresholds& t, bool early_exit) {
  anatomy::CollisionOptions o;
  o.arc_step = t.arc_step_fk;
  o.margin = t.margin;
  if (early_exit) o.early_exit_below = t.d_col;
  return o;
}

std::uint64_t sceneHash(const Scene& s) {
  core::Fnv1a64 h(core::kContentHashOffset);
  h.u64(s.robot ? s.robot->hash() : 0);
  h.u64(s.anatomy ? s.anatomy->hash() : 0);
  h.bytes(s.X_WB.matrix().data(), sizeof(double) * 16);
  for (double v :
       {s.thresholds.d_col, s.thresholds.d_sta, s.thresholds.arc_step_fk, s.thresholds.arc_step_sta,
        s.thresholds.angle_step_sta, s.thresholds.lattice_step}) {
    h.f64(v);
  }
  // The guaranteed margin hashes as before the choice existed (roadmaps keep their identity).
  if (s.thresholds.margin == anatomy::MarginRule::kPaper) {
    const char tag[] = "margin:paper";
    h.bytes(tag, sizeof(tag) - 1);
  }
  return h.digest();
}

namespace {

// The scene file's top level: valid YAML, a map, only known keys.
YAML::Node sceneRoot(const std::string& text, const Reader& rd) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SceneFileError(rd.file() + ":" + std::to_string(e.mark.line + 1) +
                         ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) rd.fail(root, "", "expected a map of scene keys");
  rd.checkKeys(root, "",
               {"name", "description", "robot", "anatomy", "base", "targets", "targets_mm", "start",
                "thresholds", "roadmap"});
  return root;
}

// `robot:`: "default" (the embedded default robot), the name of an embedded robot
// ("paper-table2", "paper-table2-transmission"), or a robot file relative to the scene file.
std::shared_ptr<const kinematics::RobotModel> sceneRobot(const YAML::Node& root, const Reader& rd) {
  const YAML::Node rn = root["robot"];
  const std::string r = rd.text(rn, "robot");
  try {
    if (r == "default") return config::loadDefaultRobot();
    if (!config::embeddedRobotText(r).empty()) return config::loadEmbeddedRobot(r);
    return config::loadRobotFile(rd.resolve(r));
  } catch (const std::exception& e) {
    rd.fail(rn, "robot", e.what());
  }
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SceneFileError(path + ": cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string dirOf(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

constexpr const char* kDefaultSceneName = "<embedded default>/config/scenes/default.yaml";

}  // namespace

Scene loadSceneText(const std::string& text, const std::string& name_for_errors,
                    const std::string& base_dir) {
  const Reader rd(name_for_errors, base_dir);
  const YAML::Node root = sceneRoot(text, rd);
  Scene s;
  s.source = name_for_errors;
  s.name = root["name"].IsDefined() ? rd.text(root["name"], "name") : name_for_errors;

  // thresholds first: the anatomy needs eps_Lat
  Thresholds& t = s.thresholds;
  if (root["thresholds"].IsDefined()) {
    const YAML::Node th = root["thresholds"];
    rd.checkKeys(th, "thresholds",
                 {"d_col_mm", "d_sta_deg", "arc_step_fk_mm", "arc_step_sta_mm",
                  "angle_step_sta_deg", "lattice_step_mm", "grid_step_mm", "margin"});
    if (th["d_col_mm"].IsDefined())
      t.d_col = rd.number(th["d_col_mm"], "thresholds.d_col_mm") * 1e-3;
    if (th["d_sta_deg"].IsDefined())
      t.d_sta = rd.number(th["d_sta_deg"], "thresholds.d_sta_deg") * kDeg;
    t.arc_step_fk = rd.positive(th, "arc_step_fk_mm", "thresholds.", t.arc_step_fk * 1e3) * 1e-3;
    t.arc_step_sta = rd.positive(th, "arc_step_sta_mm", "thresholds.", t.arc_step_sta * 1e3) * 1e-3;
    t.angle_step_sta =
        rd.positive(th, "angle_step_sta_deg", "thresholds.", t.angle_step_sta / kDeg) * kDeg;
    t.lattice_step = rd.positive(th, "lattice_step_mm", "thresholds.", t.lattice_step * 1e3) * 1e-3;
    if (th["margin"].IsDefined()) {
      const std::string m = rd.text(th["margin"], "thresholds.margin");
      if (m == "paper") {
        t.margin = anatomy::MarginRule::kPaper;
      } else if (m != "guaranteed") {
        rd.fail(th["margin"], "thresholds.margin",
                "expected guaranteed (eps_Arc/2 + eps_Lat/sqrt(3)) or paper "
                "(||0.5 [eps_Arc, eps_Lat]||), got '" +
                    m + "'");
      }
    }
  }
  // roadmap: the sampling schedule a build of this scene uses unless told otherwise.
  if (root["roadmap"].IsDefined()) {
    const YAML::Node rm = root["roadmap"];
    if (!rm.IsMap()) rd.fail(rm, "roadmap", "expected a map with keys gamma_phi, edges");
    rd.checkKeys(rm, "roadmap", {"gamma_phi", "edges"});
    if (const YAML::Node g = rm["gamma_phi"]; g.IsDefined()) {
      if (!g.IsSequence() || g.size() == 0)
        rd.fail(g, "roadmap.gamma_phi", "expected a non-empty list of gamma_phi values in (0, 1]");
      for (std::size_t i = 0; i < g.size(); ++i) {
        const std::string key = "roadmap.gamma_phi[" + std::to_string(i) + "]";
        const double v = rd.number(g[i], key);
        if (!(v > 0 && v <= 1)) rd.fail(g[i], key, "expected a value in (0, 1]");
        s.roadmap_gammas.push_back(v);
      }
    }
    if (const YAML::Node e = rm["edges"]; e.IsDefined()) {
      s.roadmap_edges = rd.text(e, "roadmap.edges");
      if (s.roadmap_edges != "mutual" && s.roadmap_edges != "union")
        rd.fail(e, "roadmap.edges", "expected mutual or union, got '" + s.roadmap_edges + "'");
    }
  }
  anatomy::AnatomyOptions ao;
  ao.lattice_step = t.lattice_step;
  if (root["thresholds"].IsDefined() && root["thresholds"]["grid_step_mm"].IsDefined()) {
    ao.grid_step = rd.positive(root["thresholds"], "grid_step_mm", "thresholds.", 1) * 1e-3;
  }

  s.robot = sceneRobot(root, rd);

  // anatomy
  const YAML::Node an = root["anatomy"];
  if (!an.IsDefined()) rd.fail(root, "anatomy", "missing (a list of meshes)");
  if (!an.IsSequence() || an.size() == 0)
    rd.fail(an, "anatomy", "expected a non-empty list of meshes");
  bool have_landmarks = false;
  anatomy::VentricleLandmarks landmarks;
  std::vector<anatomy::MeshFile> files;
  std::vector<YAML::Node> file_nodes;
  std::shared_ptr<const anatomy::Anatomy> gen_anatomy;
  for (std::size_t i = 0; i < an.size(); ++i) {
    const YAML::Node m = an[i];
    const std::string key = "anatomy[" + std::to_string(i) + "]";
    rd.checkKeys(
        m, key,
        {"file", "units", "role", "variable", "generate", "voxel_mm", "enlargement", "septum"});
    anatomy::MeshRole role = anatomy::MeshRole::kCavityWall;
    const std::string rs = rd.text(m["role"], key + ".role");
    if (rs == "cavity_wall")
      role = anatomy::MeshRole::kCavityWall;
    else if (rs == "forbidden_structure")
      role = anatomy::MeshRole::kForbiddenStructure;
    else
      rd.fail(m["role"], key + ".role",
              "expected cavity_wall or forbidden_structure, got '" + rs + "'");
    if (m["generate"].IsDefined() == m["file"].IsDefined())
      rd.fail(m, key, "expected exactly one of file or generate");
    if (m["generate"].IsDefined()) {
      if (an.size() != 1)
        rd.fail(m, key, "a generated anatomy cannot be combined with other meshes");
      if (role != anatomy::MeshRole::kCavityWall)
        rd.fail(m["role"], key + ".role", "generated ventricles are a cavity_wall");
      if (m["variable"].IsDefined())
        rd.fail(m["variable"], key + ".variable", "applies to file: entries (.mat files) only");
      anatomy::VentriclePreset preset;
      try {
        preset = anatomy::parseVentriclePreset(rd.text(m["generate"], key + ".generate"));
      } catch (const std::invalid_argument& e) {
        rd.fail(m["generate"], key + ".generate", e.what());
      }
      const double voxel = rd.positive(m, "voxel_mm", key + ".", 1.0) * 1e-3;
      if (voxel < 0.25e-3 || voxel > 5e-3)
        rd.fail(m["voxel_mm"], key + ".voxel_mm", "expected 0.25..5");
      const double enlargement = rd.positive(m, "enlargement", key + ".", 1.0);
      if (enlargement < 0.5 || enlargement > 3.0)
        rd.fail(m["enlargement"], key + ".enlargement", "expected 0.5..3");
      if (enlargement != 1.0 && preset == anatomy::VentriclePreset::kNormal)
        rd.fail(m["enlargement"], key + ".enlargement",
                "applies to the hydrocephalus presets only");
      anatomy::Septum septum = anatomy::Septum::kIntact;
      if (m["septum"].IsDefined()) {
        try {
          septum = anatomy::parseSeptum(rd.text(m["septum"], key + ".septum"));
        } catch (const std::invalid_argument& e) {
          rd.fail(m["septum"], key + ".septum", e.what());
        }
      }
      const GeneratedEntry e = generated(preset, voxel, enlargement, septum, ao);
      gen_anatomy = e.anatomy;
      landmarks = e.landmarks;
      have_landmarks = true;
    } else {
      for (const char* g : {"voxel_mm", "enlargement", "septum"}) {
        if (m[g].IsDefined()) rd.fail(m[g], key + "." + g, "applies to generate: entries only");
      }
      anatomy::MeshFile f;
      f.path = rd.resolve(rd.text(m["file"], key + ".file"));
      try {
        f.units = anatomy::parseLengthUnit(rd.text(m["units"], key + ".units"));
      } catch (const std::invalid_argument& e) {
        rd.fail(m["units"], key + ".units", e.what());
      }
      f.role = role;
      // variable: the face-vertex struct of a MAT file (none: the file's only one).
      if (m["variable"].IsDefined()) {
        f.variable = rd.text(m["variable"], key + ".variable");
        if (!anatomy::isMatFile(f.path))
          rd.fail(m["variable"], key + ".variable", "applies to .mat files only");
        if (f.variable.empty()) rd.fail(m["variable"], key + ".variable", "expected a name");
      }
      files.push_back(f);
      file_nodes.push_back(m);
    }
  }
  if (gen_anatomy) {
    s.anatomy = gen_anatomy;
  } else {
    try {
      s.anatomy = anatomy::Anatomy::fromFiles(files, ao);
    } catch (const std::exception& e) {
      rd.fail(an, "anatomy", e.what());
    }
  }

  // base pose
  const YAML::Node bn = root["base"];
  if (!bn.IsDefined()) rd.fail(root, "base", "missing");
  if (bn.IsScalar()) {
    if (bn.Scalar() != "generator")
      rd.fail(bn, "base", "expected 'generator' or a map with position_mm, direction");
    if (!have_landmarks) rd.fail(bn, "base", "'generator' needs a generated anatomy");
    s.X_WB = basePose(landmarks.entry_W, landmarks.entry_dir_W, 0.0);
  } else {
    rd.checkKeys(bn, "base", {"position_mm", "direction", "roll_deg"});
    const Eigen::Vector3d p = rd.vec3(bn["position_mm"], "base.position_mm") * 1e-3;
    const Eigen::Vector3d d = rd.vec3(bn["direction"], "base.direction");
    if (!(d.norm() > 1e-9))
      rd.fail(bn["direction"], "base.direction", "expected a non-zero vector");
    const double roll =
        bn["roll_deg"].IsDefined() ? rd.number(bn["roll_deg"], "base.roll_deg") * kDeg : 0.0;
    s.X_WB = basePose(p, d, roll);
  }

  // targets
  if (root["targets"].IsDefined() && root["targets_mm"].IsDefined()) {
    rd.fail(root["targets"], "targets", "give either targets: generator or targets_mm, not both");
  }
  if (root["targets"].IsDefined()) {
    const YAML::Node tn = root["targets"];
    if (!tn.IsScalar() || tn.Scalar() != "generator")
      rd.fail(tn, "targets", "expected 'generator' (or use targets_mm)");
    if (!have_landmarks) rd.fail(tn, "targets", "'generator' needs a generated anatomy");
    s.targets_W = landmarks.floor_targets_W;
  } else if (root["targets_mm"].IsDefined()) {
    const YAML::Node tn = root["targets_mm"];
    if (!tn.IsSequence()) rd.fail(tn, "targets_mm", "expected a list of [x, y, z]");
    for (std::size_t i = 0; i < tn.size(); ++i) {
      s.targets_W.push_back(rd.vec3(tn[i], "targets_mm[" + std::to_string(i) + "]") * 1e-3);
    }
  }

  // start configuration: phi [mm] per section and tip angles alpha^T [deg] per tube (default:
  // retracted, phi = 0 and alpha^T = 0: the tip at the base, safe when the base is valid).
  {
    const int ns = s.robot->numSections(), nt = s.robot->numTubes();
    s.start_phi = Eigen::VectorXd::Zero(ns);
    s.start_alpha_tip = Eigen::VectorXd::Zero(nt);
    if (root["start"].IsDefined()) {
      const YAML::Node st = root["start"];
      rd.checkKeys(st, "start", {"phi_mm", "alpha_tip_deg"});
      auto list = [&](const char* key, int n, double scale, Eigen::VectorXd& out) {
        const YAML::Node l = st[key];
        if (!l.IsDefined()) return;
        if (!l.IsSequence() || static_cast<int>(l.size()) != n)
          rd.fail(l, std::string("start.") + key,
                  "expected a list of " + std::to_string(n) + " numbers, innermost first");
        for (int i = 0; i < n; ++i) {
          out[i] = rd.number(l[static_cast<std::size_t>(i)],
                             std::string("start.") + key + "[" + std::to_string(i) + "]") *
                   scale;
        }
      };
      list("phi_mm", ns, 1e-3, s.start_phi);
      list("alpha_tip_deg", nt, kDeg, s.start_alpha_tip);
      for (int k = 0; k < ns; ++k) {
        if (s.start_phi[k] < 0 || s.start_phi[k] > s.robot->sections()[k].phi_max + 1e-12)
          rd.fail(st["phi_mm"], "start.phi_mm",
                  "section " + std::to_string(k) + " outside 0.." +
                      fmt(s.robot->sections()[k].phi_max * 1e3) + " mm");
      }
    }
  }

  // validation: the base inside the cavity with room for the outer tube and the threshold
  // (the d_col of the bare base point), every target inside the cavity.
  {
    double outer = 0;
    for (const auto& tube : s.robot->tubes()) outer = std::max(outer, tube.outer_radius);
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    const double d =
        s.anatomy->collisionDistance(s.X_WB, &zero, &outer, 1, collisionOptions(t, false));
    const Eigen::Vector3d p = s.X_WB.translation() * 1e3;
    const std::string at = "[" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + "] mm";
    if (!s.anatomy->inside(s.X_WB.translation()))
      rd.fail(bn, "base", "the base " + at + " lies outside the cavity");
    if (d < t.d_col) {
      rd.fail(bn, "base",
              "the base " + at + " is too close to the wall: d_col of the bare base " +
                  fmt(d * 1e3) + " mm < d_col threshold " + fmt(t.d_col * 1e3) +
                  " mm (outer radius " + fmt(outer * 1e3) + " mm, nearest wall " +
                  fmt(s.anatomy->nearest(s.X_WB.translation()).distance * 1e3) + " mm)");
    }
    for (std::size_t i = 0; i < s.targets_W.size(); ++i) {
      if (!s.anatomy->inside(s.targets_W[i])) {
        const Eigen::Vector3d q = s.targets_W[i] * 1e3;
        const YAML::Node tn =
            root["targets_mm"].IsDefined() ? root["targets_mm"][i] : root["targets"];
        rd.fail(tn, "targets[" + std::to_string(i) + "]",
                "[" + fmt(q.x()) + ", " + fmt(q.y()) + ", " + fmt(q.z()) +
                    "] mm lies outside the cavity");
      }
    }
  }
  s.hash = sceneHash(s);
  return s;
}

Scene loadScene(const std::string& path) {
  return loadSceneText(readFile(path), path, dirOf(path));
}

Scene defaultScene() {
  Scene s = loadSceneText(std::string(defaultSceneText()), kDefaultSceneName, "");
  s.source = "<embedded default>";
  return s;
}

std::shared_ptr<const kinematics::RobotModel> loadSceneRobot(const std::string& path) {
  const Reader rd(path, dirOf(path));
  return sceneRobot(sceneRoot(readFile(path), rd), rd);
}

std::shared_ptr<const kinematics::RobotModel> defaultSceneRobot() {
  const Reader rd(kDefaultSceneName, "");
  return sceneRobot(sceneRoot(std::string(defaultSceneText()), rd), rd);
}

}  // namespace ctr::scene
