// Robot YAML files to RobotModel (schema: config/robots/README.md). Every problem becomes a
// ConfigError naming the file, the line, the key and what was expected; yaml-cpp stays here.
#include "ctr/config/robot_file.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "default_robot.h"

namespace ctr::config {
namespace {

namespace fs = std::filesystem;
using kinematics::SectionKind;
using kinematics::SectionParams;
using kinematics::TubeParams;

constexpr double kMm = 1e-3;  // [m] per mm

std::string formatMessage(const std::string& file, const std::string& key, int line,
                          const std::string& message) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!key.empty()) out += key + ": ";
  return out + message;
}

int lineOf(const YAML::Node& node) { return node.IsDefined() ? node.Mark().line + 1 : 0; }

/// What a node is, for "got ..." in messages.
std::string describe(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar: {
      std::string s = node.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return "'" + s + "'";
    }
    default:
      return "an undefined value";
  }
}

std::string formatMm(double v_mm) {
  std::ostringstream os;
  os << v_mm << " mm";
  return os.str();
}

/// Which of two alternative keys a file used (e.g. outer_diameter_mm / outer_radius_mm).
struct Choice {
  std::string key;
  double value = 0;
};

/// Reads one file's YAML tree; throws ConfigError with the file name on the first problem.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& message) const {
    throw ConfigError(file_, key, lineOf(at), message);
  }

  /// Rejects keys outside `allowed` (typos would otherwise be silently ignored) and duplicates.
  void checkKeys(const YAML::Node& map, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    std::set<std::string> seen;
    for (const auto& kv : map) {
      const std::string where = path.empty() ? "" : path + ".";
      if (!kv.first.IsScalar())
        fail(kv.first, path, "expected plain keys, got " + describe(kv.first));
      const std::string& k = kv.first.Scalar();
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || k == a;
        list += list.empty() ? a : std::string(", ") + a;
      }
      if (!known) fail(kv.first, where + k, "unknown key; expected one of " + list);
      if (!seen.insert(k).second) fail(kv.first, where + k, "expected each key once, got it twice");
    }
  }

  /// A finite number (node must be a scalar).
  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a number, got " + describe(node));
    const std::string& text = node.Scalar();
    const char* first = text.data();
    const char* last = text.data() + text.size();
    if (first != last && *first == '+') ++first;
    double v = 0;
    auto [end, ec] = std::from_chars(first, last, v);
    // YAML spells infinity and NaN .inf, -.inf, .nan (any case); from_chars does not read them.
    std::string word(first, last);
    if (!word.empty() && word[0] == '-') word.erase(0, 1);
    for (char& ch : word) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const bool yaml_special = word == ".inf" || word == ".nan";
    if (yaml_special || (ec == std::errc() && end == last && !std::isfinite(v)) ||
        ec == std::errc::result_out_of_range) {
      fail(node, key, "expected a finite number, got " + describe(node));
    }
    if (ec != std::errc() || end != last)
      fail(node, key, "expected a number, got " + describe(node));
    return v;
  }

  double required(const YAML::Node& map, const std::string& path, const char* name,
                  const char* what) const {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) fail(map, path + name, std::string("missing; expected ") + what);
    return number(n, path + name);
  }

  /// Exactly one of two alternative keys (e.g. outer_diameter_mm or outer_radius_mm).
  Choice oneOf(const YAML::Node& map, const std::string& path, const char* a, const char* b) const {
    const YAML::Node na = map[a];
    const YAML::Node nb = map[b];
    if (na.IsDefined() && nb.IsDefined()) {
      fail(nb, path + b, std::string("expected only one of ") + a + " and " + b);
    }
    if (!na.IsDefined() && !nb.IsDefined()) {
      fail(map, path + a, std::string("missing; expected ") + a + " or " + b);
    }
    const char* k = na.IsDefined() ? a : b;
    return {k, number(na.IsDefined() ? na : nb, path + k)};
  }

  void checkPositive(const YAML::Node& at, const std::string& key, double v) const {
    if (!(v > 0)) fail(at, key, "expected a positive number, got " + describe(at));
  }
  void checkNonNegative(const YAML::Node& at, const std::string& key, double v) const {
    if (!(v >= 0)) fail(at, key, "expected a number >= 0, got " + describe(at));
  }

  /// Poisson's ratio, in (-1, 0.5).
  double poissonRatio(const YAML::Node& node, const std::string& key) const {
    const double nu = number(node, key);
    if (!(nu > -1 && nu < 0.5))
      fail(node, key, "expected a number in (-1, 0.5), got " + describe(node));
    return nu;
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(node, key, "expected a string, got " + describe(node));
    return node.Scalar();
  }

 private:
  std::string file_;
};

/// Per-tube data the loader needs besides TubeParams.
struct TubeEntry {
  TubeParams params;
  YAML::Node node;
  std::string path;       // "tubes[i]."
  std::string outer_key;  // outer_diameter_mm or outer_radius_mm
  bool has_phi_max = false;
  double phi_max = 0;  // [m], plain tubes only
  bool curved() const { return params.kappa > 0 && params.curved_length > 0; }
};

TubeEntry readTube(const Reader& r, const YAML::Node& node, int index, double default_nu,
                   bool have_default_nu, std::string& stiffness_form) {
  TubeEntry t;
  t.node = node;
  t.path = "tubes[" + std::to_string(index) + "].";
  const std::string& p = t.path;
  if (!node.IsMap())
    r.fail(node, "tubes[" + std::to_string(index) + "]", "expected a map, got " + describe(node));
  r.checkKeys(
      node, p.substr(0, p.size() - 1),
      {"name", "length_mm", "curved_length_mm", "curvature_per_mm", "relative_bending_stiffness",
       "youngs_modulus_gpa", "poisson_ratio", "outer_diameter_mm", "outer_radius_mm",
       "inner_diameter_mm", "inner_radius_mm", "phi_max_mm"});
  TubeParams& tp = t.params;
  const YAML::Node name = node["name"];
  tp.name = name.IsDefined() ? r.string(name, p + "name") : "tube" + std::to_string(index + 1);

  const double length_mm =
      r.required(node, p, "length_mm", "the total length (clamp to distal end) in mm");
  r.checkPositive(node["length_mm"], p + "length_mm", length_mm);
  const double curved_mm =
      r.required(node, p, "curved_length_mm", "the precurved distal length in mm (0 if straight)");
  r.checkNonNegative(node["curved_length_mm"], p + "curved_length_mm", curved_mm);
  if (curved_mm > length_mm) {
    r.fail(node["curved_length_mm"], p + "curved_length_mm",
           "expected at most length_mm (" + formatMm(length_mm) + "), got " + formatMm(curved_mm));
  }
  const double kappa =
      r.required(node, p, "curvature_per_mm", "the precurvature in 1/mm (0 if straight)");
  r.checkNonNegative(node["curvature_per_mm"], p + "curvature_per_mm", kappa);
  if (kappa > 0 && curved_mm == 0) {
    r.fail(
        node["curvature_per_mm"], p + "curvature_per_mm",
        "expected 0 for a tube with curved_length_mm 0, got " + describe(node["curvature_per_mm"]));
  }
  tp.length = length_mm * kMm;
  tp.curved_length = curved_mm * kMm;
  tp.kappa = kappa / kMm;

  double nu = default_nu;
  const YAML::Node nu_node = node["poisson_ratio"];
  if (nu_node.IsDefined()) {
    nu = r.poissonRatio(nu_node, p + "poisson_ratio");
  } else if (!have_default_nu) {
    r.fail(node, p + "poisson_ratio", "missing; expected poisson_ratio here or at the top level");
  }

  const Choice outer = r.oneOf(node, p, "outer_diameter_mm", "outer_radius_mm");
  r.checkPositive(node[outer.key], p + outer.key, outer.value);
  t.outer_key = outer.key;
  tp.outer_radius = (outer.key == "outer_diameter_mm" ? 0.5 : 1.0) * outer.value * kMm;
  const Choice inner = r.oneOf(node, p, "inner_diameter_mm", "inner_radius_mm");
  r.checkNonNegative(node[inner.key], p + inner.key, inner.value);
  tp.inner_radius = (inner.key == "inner_diameter_mm" ? 0.5 : 1.0) * inner.value * kMm;
  if (tp.inner_radius >= tp.outer_radius) {
    r.fail(node[inner.key], p + inner.key,
           "expected less than the outer size (" + outer.key + " " + describe(node[outer.key]) +
               "), got " + describe(node[inner.key]));
  }

  const Choice stiff = r.oneOf(node, p, "youngs_modulus_gpa", "relative_bending_stiffness");
  r.checkPositive(node[stiff.key], p + stiff.key, stiff.value);
  if (stiffness_form.empty()) stiffness_form = stiff.key;
  if (stiff.key != stiffness_form) {
    r.fail(node[stiff.key], p + stiff.key,
           "expected " + stiffness_form +
               " as in tubes[0] (only stiffness ratios matter, so "
               "all tubes must give stiffness the same way)");
  }
  if (stiff.key == "youngs_modulus_gpa") {
    tp.bending_stiffness =
        kinematics::bendingStiffness(stiff.value * 1e9, tp.outer_radius, tp.inner_radius);
  } else {
    tp.bending_stiffness = stiff.value;  // relative units [N m^2]: only ratios matter
  }
  tp.torsional_stiffness = tp.bending_stiffness / (1 + nu);  // GJ = EI/(1+nu) (SPEC 1.1)

  const YAML::Node phi = node["phi_max_mm"];
  t.has_phi_max = phi.IsDefined();
  if (t.has_phi_max) {
    const double v = r.number(phi, p + "phi_max_mm");
    r.checkNonNegative(phi, p + "phi_max_mm", v);
    if (v > length_mm) {
      r.fail(phi, p + "phi_max_mm",
             "expected at most length_mm (" + formatMm(length_mm) + "), got " + formatMm(v));
    }
    t.phi_max = v * kMm;
  }
  return t;
}

/// Each tube must fit inside the next outer one.
void checkNesting(const Reader& r, const std::vector<TubeEntry>& tubes) {
  for (std::size_t i = 0; i + 1 < tubes.size(); ++i) {
    const TubeEntry& a = tubes[i];
    const TubeEntry& b = tubes[i + 1];
    if (a.params.outer_radius > b.params.inner_radius) {
      const bool diameter = a.outer_key == "outer_diameter_mm";
      const double f = (diameter ? 2.0 : 1.0) / kMm;
      r.fail(a.node[a.outer_key], a.path + a.outer_key,
             std::string("expected at most the inner") + (diameter ? " diameter" : " radius") +
                 " of the next outer tube '" + b.params.name + "' (" +
                 formatMm(b.params.inner_radius * f) + "), got " +
                 formatMm(a.params.outer_radius * f) +
                 ": an inner tube wider than the tube around it");
    }
  }
}

std::vector<SectionParams> readSections(const Reader& r, const YAML::Node& list,
                                        const std::vector<TubeEntry>& tubes) {
  if (!list.IsSequence() || list.size() == 0) {
    r.fail(list, "sections", "expected a non-empty list of sections, got " + describe(list));
  }
  std::vector<SectionParams> out;
  int next_tube = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YAML::Node node = list[k];
    const std::string path = "sections[" + std::to_string(k) + "]";
    if (!node.IsMap()) r.fail(node, path, "expected a map, got " + describe(node));
    r.checkKeys(node, path, {"kind", "tubes", "phi_max_mm"});
    SectionParams sp;
    const YAML::Node kind = node["kind"];
    if (!kind.IsDefined()) r.fail(node, path + ".kind", "missing; expected ZC, FC or VC");
    const std::string kind_text = r.string(kind, path + ".kind");
    int want_tubes = 1;
    if (kind_text == "ZC" || kind_text == "zc") {
      sp.kind = SectionKind::kZeroCurvature;
    } else if (kind_text == "FC" || kind_text == "fc") {
      sp.kind = SectionKind::kFixedCurvature;
    } else if (kind_text == "VC" || kind_text == "vc") {
      sp.kind = SectionKind::kVariableCurvature;
      want_tubes = 2;
    } else {
      r.fail(kind, path + ".kind", "expected one of ZC, FC, VC, got " + describe(kind));
    }
    const YAML::Node names = node["tubes"];
    if (!names.IsDefined()) r.fail(node, path + ".tubes", "missing; expected a list of tube names");
    if (!names.IsSequence())
      r.fail(names, path + ".tubes", "expected a list of tube names, got " + describe(names));
    if (static_cast<int>(names.size()) != want_tubes) {
      r.fail(names, path + ".tubes",
             std::string("expected exactly ") + (want_tubes == 2 ? "two tubes" : "one tube") +
                 " for a " + kind_text + " section, got " + std::to_string(names.size()));
    }
    sp.first_tube = next_tube;
    sp.num_tubes = want_tubes;
    for (int j = 0; j < want_tubes; ++j) {
      const std::string key = path + ".tubes[" + std::to_string(j) + "]";
      const std::string name = r.string(names[j], key);
      if (next_tube >= static_cast<int>(tubes.size())) {
        r.fail(names[j], key,
               "expected no more tubes (all " + std::to_string(tubes.size()) +
                   " are in earlier sections), got '" + name + "'");
      }
      const TubeEntry& t = tubes[next_tube];
      if (name != t.params.name) {
        r.fail(names[j], key,
               "expected '" + t.params.name +
                   "' (sections list the tubes in order, innermost "
                   "first), got '" +
                   name + "'");
      }
      if (sp.kind == SectionKind::kZeroCurvature && t.curved()) {
        r.fail(kind, path + ".kind",
               "expected FC for the curved tube '" + name + "' (ZC is straight)");
      }
      if (sp.kind != SectionKind::kZeroCurvature && !t.curved()) {
        r.fail(kind, path + ".kind",
               "expected ZC for the straight tube '" + name + "' (" + kind_text +
                   " needs curved tubes)");
      }
      if (t.has_phi_max) {
        r.fail(t.node["phi_max_mm"], t.path + "phi_max_mm",
               "expected no phi_max_mm on a tube when sections are given (set it on the section)");
      }
      ++next_tube;
    }
    const double phi_mm = r.required(node, path + ".", "phi_max_mm", "the extension limit in mm");
    r.checkNonNegative(node["phi_max_mm"], path + ".phi_max_mm", phi_mm);
    for (int j = 0; j < want_tubes; ++j) {
      const TubeParams& t = tubes[sp.first_tube + j].params;
      if (phi_mm * kMm > t.length * (1 + 1e-12)) {
        r.fail(node["phi_max_mm"], path + ".phi_max_mm",
               "expected at most the length of tube '" + t.name + "' (" + formatMm(t.length / kMm) +
                   "), got " + formatMm(phi_mm));
      }
    }
    sp.phi_max = phi_mm * kMm;
    out.push_back(sp);
  }
  if (next_tube != static_cast<int>(tubes.size())) {
    r.fail(list, "sections",
           "expected every tube in a section; '" + tubes[next_tube].params.name + "' is in none");
  }
  return out;
}

/// Plain tubes: each its own section (FC if curved, ZC if straight) with its phi_max_mm.
std::vector<SectionParams> plainSections(const Reader& r, const std::vector<TubeEntry>& tubes) {
  std::vector<SectionParams> out;
  for (std::size_t i = 0; i < tubes.size(); ++i) {
    const TubeEntry& t = tubes[i];
    if (!t.has_phi_max) {
      r.fail(t.node, t.path + "phi_max_mm",
             "missing; expected the tube's extension limit in mm (or a sections list)");
    }
    SectionParams sp;
    sp.kind = t.curved() ? SectionKind::kFixedCurvature : SectionKind::kZeroCurvature;
    sp.first_tube = static_cast<int>(i);
    sp.num_tubes = 1;
    sp.phi_max = t.phi_max;
    out.push_back(sp);
  }
  return out;
}

std::shared_ptr<const kinematics::RobotModel> parse(const std::string& text,
                                                    const std::string& file) {
  const Reader r(file);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, "", e.mark.line >= 0 ? e.mark.line + 1 : 0,
                      "expected valid YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    r.fail(root, "",
           "expected a map with keys name, tubes, sections, got " +
               (root.IsNull() ? std::string("an empty document") : describe(root)));
  }
  r.checkKeys(root, "",
              {"name", "description", "poisson_ratio", "transmission", "tubes", "sections"});

  std::string name = fs::path(file).stem().string();
  if (root["name"].IsDefined()) name = r.string(root["name"], "name");
  if (root["description"].IsDefined()) r.string(root["description"], "description");
  const YAML::Node nu_node = root["poisson_ratio"];
  const double nu = nu_node.IsDefined() ? r.poissonRatio(nu_node, "poisson_ratio") : 0.0;
  // `transmission:` how the base angle reaches each tube (SPEC 1.2). Absent: physical, what
  // every robot file written before the key existed means.
  kinematics::Transmission transmission = kinematics::Transmission::kPhysical;
  if (const YAML::Node tn = root["transmission"]; tn.IsDefined()) {
    const std::string t = r.string(tn, "transmission");
    if (t == "none") {
      transmission = kinematics::Transmission::kNone;
    } else if (t != "physical") {
      r.fail(tn, "transmission",
             "expected none (base angles act at the base plane) or physical (length - s_end), "
             "got " +
                 describe(tn));
    }
  }

  const YAML::Node tube_list = root["tubes"];
  if (!tube_list.IsDefined())
    r.fail(root, "tubes", "missing; expected a list of tubes, innermost first");
  if (!tube_list.IsSequence() || tube_list.size() == 0) {
    r.fail(tube_list, "tubes", "expected a non-empty list of tubes, got " + describe(tube_list));
  }
  std::vector<TubeEntry> tubes;
  std::string stiffness_form;
  std::set<std::string> names;
  for (std::size_t i = 0; i < tube_list.size(); ++i) {
    tubes.push_back(
        readTube(r, tube_list[i], static_cast<int>(i), nu, nu_node.IsDefined(), stiffness_form));
    if (!names.insert(tubes.back().params.name).second) {
      r.fail(tube_list[i]["name"], tubes.back().path + "name",
             "expected a unique tube name, got '" + tubes.back().params.name + "' twice");
    }
  }
  checkNesting(r, tubes);

  const YAML::Node section_list = root["sections"];
  std::vector<SectionParams> sections =
      section_list.IsDefined() ? readSections(r, section_list, tubes) : plainSections(r, tubes);
  std::vector<TubeParams> params;
  for (const TubeEntry& t : tubes) params.push_back(t.params);
  try {
    return std::make_shared<const kinematics::RobotModel>(std::move(params), std::move(sections),
                                                          name, transmission);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, "", 0, std::string("rejected by the robot model: ") + e.what());
  }
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string key, int line, const std::string& message)
    : std::runtime_error(formatMessage(file, key, line, message)),
      file_(std::move(file)),
      key_(std::move(key)),
      line_(line) {}

std::shared_ptr<const kinematics::RobotModel> loadRobotText(const std::string& text,
                                                            const std::string& name_for_errors) {
  try {
    return parse(text, name_for_errors);
  } catch (const YAML::Exception& e) {  // backstop: a yaml-cpp corner the reader did not foresee
    throw ConfigError(name_for_errors, "", e.mark.line >= 0 ? e.mark.line + 1 : 0,
                      "expected a valid robot file: " + e.msg);
  }
}

std::shared_ptr<const kinematics::RobotModel> loadRobotFile(const std::string& path) {
  if (!isFile(path)) {
    throw ConfigError(path, "", 0, "expected a readable robot YAML file: no such file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open())
    throw ConfigError(path, "", 0, "expected a readable robot YAML file: cannot open it");
  std::ostringstream text;
  text << in.rdbuf();
  return loadRobotText(text.str(), path);
}

std::string_view defaultRobotText() { return detail::kEmbeddedRobots[0].text; }

std::shared_ptr<const kinematics::RobotModel> loadDefaultRobot() {
  return loadRobotText(std::string(defaultRobotText()), "<embedded>/paper-table2.yaml");
}

std::vector<std::string> embeddedRobotNames() {
  std::vector<std::string> names;
  for (const detail::EmbeddedRobot& r : detail::kEmbeddedRobots) names.emplace_back(r.name);
  return names;
}

std::string_view embeddedRobotText(std::string_view name) {
  for (const detail::EmbeddedRobot& r : detail::kEmbeddedRobots) {
    if (r.name == name) return r.text;
  }
  return {};
}

std::shared_ptr<const kinematics::RobotModel> loadEmbeddedRobot(std::string_view name) {
  const std::string_view text = embeddedRobotText(name);
  const std::string file = "<embedded>/" + std::string(name) + ".yaml";
  if (text.empty()) {
    std::string known;
    for (const detail::EmbeddedRobot& r : detail::kEmbeddedRobots)
      known += (known.empty() ? "" : ", ") + std::string(r.name);
    throw ConfigError(file, "", 0, "expected one of the embedded robots (" + known + ")");
  }
  return loadRobotText(std::string(text), file);
}

}  // namespace ctr::config
