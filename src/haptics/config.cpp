#include "ctr/haptics/config.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "ctr/core/units.h"

namespace ctr::haptics {
namespace {
constexpr double kDeg = core::kDegToRad;

std::string formatMessage(const std::string& file, int line, const std::string& key,
                          const std::string& message) {
  std::string out = file;
  if (line > 0) out += ":" + std::to_string(line);
  out += ": ";
  if (!key.empty()) out += key + ": ";
  out += message;
  for (char& ch : out) {
    if (ch == '\n') ch = ' ';
  }
  return out;
}

int lineOf(const YAML::Node& n) {
  return n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
}

struct Ctx {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& why) const {
    throw HapticsConfigError(file, lineOf(at), key, why);
  }
  /// A map whose keys are all in `allowed` (a typo must not silently keep a default).
  void keys(const YAML::Node& n, const std::string& section,
            std::initializer_list<const char*> allowed) const {
    if (!n.IsMap()) fail(n, section, "expected a map");
    for (const auto& kv : n) {
      const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
      bool ok = false;
      std::string list;
      for (const char* a : allowed) {
        ok = ok || k == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!ok) {
        fail(kv.first, section.empty() ? k : section + "." + k,
             "unknown key; expected one of " + list);
      }
    }
  }
  double number(const YAML::Node& v, const std::string& key) const {
    if (!v.IsScalar()) fail(v, key, "expected a number");
    try {
      return v.as<double>();
    } catch (const YAML::Exception&) {
      fail(v, key, "expected a number, got '" + v.Scalar() + "'");
    }
  }
  double get(const YAML::Node& n, const std::string& section, const std::string& key, double dflt,
             double scale, double lo, double hi) const {
    const YAML::Node v = n[key];
    if (!v) return dflt;
    const double x = number(v, section + "." + key);
    if (!std::isfinite(x) || x < lo || x > hi) {
      fail(v, section + "." + key,
           "expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
               v.Scalar());
    }
    return x * scale;
  }
  bool flag(const YAML::Node& n, const std::string& section, const std::string& key,
            bool dflt) const {
    const YAML::Node v = n[key];
    if (!v) return dflt;
    bool b = false;
    if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b)) {
      fail(v, section + "." + key, "expected true or false");
    }
    return b;
  }
};

void friction(const Ctx& c, const YAML::Node& n, const std::string& name, FrictionParams& p) {
  if (!n) return;
  p.f_c = c.get(n, name, "f_C_N", p.f_c, 1.0, 0.0, 30.0);
  p.f_s = c.get(n, name, "f_S_N", p.f_s, 1.0, 0.0, 30.0);
  p.v_s = c.get(n, name, "v_s_mm_per_s", p.v_s * 1e3, 1e-3, 1e-3, 1e4);
  p.sigma0 = c.get(n, name, "sigma0_N_per_mm", p.sigma0 * 1e-3, 1e3, 1e-4, 100.0);
  p.sigma1 = c.get(n, name, "sigma1_Ns_per_mm", p.sigma1 * 1e-3, 1e3, 0.0, 10.0);
  p.sigma2 = c.get(n, name, "sigma2_Ns_per_mm", p.sigma2 * 1e-3, 1e3, 0.0, 10.0);
  p.z_ba_ratio = c.get(n, name, "z_ba_ratio", p.z_ba_ratio, 1.0, 0.01, 0.99);
  p.theta_apex = c.get(n, name, "theta_apex_deg", p.theta_apex / kDeg, kDeg, 0.0, 179.0);
  if (p.f_s < p.f_c) c.fail(n["f_S_N"], name + ".f_S_N", "expected f_S_N >= f_C_N");
  if (p.f_c <= 0) c.fail(n["f_C_N"], name + ".f_C_N", "expected f_C_N > 0");
}

void range(const Ctx& c, const YAML::Node& n, const std::string& name, ConstraintRange& r) {
  if (!n) return;
  c.keys(n, name, {"full_mm", "max_mm"});
  r.d_full = c.get(n, name, "full_mm", r.d_full * 1e3, 1e-3, 0.0, 1000.0);
  r.d_max = c.get(n, name, "max_mm", r.d_max * 1e3, 1e-3, 0.0, 1000.0);
  if (r.d_max <= r.d_full) c.fail(n, name + ".max_mm", "expected max_mm > full_mm");
}

}  // namespace

HapticsConfigError::HapticsConfigError(const std::string& file, int line, const std::string& key,
                                       const std::string& message)
    : std::runtime_error(formatMessage(file, line, key, message)),
      file_(file),
      key_(key),
      line_(line) {}

HapticsConfig loadHapticsConfig(const std::string& path) {
  return loadHapticsConfigText(readHapticsConfigFile(path), path);
}

std::string readHapticsConfigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw HapticsConfigError(path, 0, "", "cannot read the file");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw HapticsConfigError(path, 0, "", "cannot read the file");
  return text;
}

HapticsConfig defaultHapticsConfig() {
  return loadHapticsConfigText(std::string(defaultHapticsConfigText()),
                               "<embedded haptics default>");
}

HapticsConfig loadHapticsConfigText(const std::string& text, const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw HapticsConfigError(path, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                             "not valid YAML: " + e.msg);
  }
  const Ctx c{path};
  HapticsConfig h;
  if (!root.IsDefined() || root.IsNull()) return h;  // an empty file: every default
  c.keys(root, "", {"mapping", "gvf", "frvf", "device", "loop"});
  TickConfig& t = h.tick;
  if (const auto m = root["mapping"]) {
    c.keys(m, "mapping", {"scale", "offset_mm"});
    t.mapping.scale = c.get(m, "mapping", "scale", t.mapping.scale, 1.0, 1e-3, 1e3);
    if (const auto o = m["offset_mm"]) {
      if (!o.IsSequence() || o.size() != 3) c.fail(o, "mapping.offset_mm", "expected [x, y, z]");
      for (int i = 0; i < 3; ++i) {
        const std::string k = "mapping.offset_mm[" + std::to_string(i) + "]";
        const double x = c.number(o[i], k);
        if (!std::isfinite(x) || std::abs(x) > 1e4) c.fail(o[i], k, "expected |x| <= 10000 mm");
        t.mapping.offset_W[i] = x * 1e-3;
      }
    }
  }
  if (const auto g = root["gvf"]) {
    std::initializer_list<const char*> k = {"f_C_N",
                                            "f_S_N",
                                            "v_s_mm_per_s",
                                            "theta_apex_deg",
                                            "sigma0_N_per_mm",
                                            "sigma1_Ns_per_mm",
                                            "sigma2_Ns_per_mm",
                                            "z_ba_ratio",
                                            "blend_mm",
                                            "range"};
    c.keys(g, "gvf", k);
  }
  if (const auto f = root["frvf"]) {
    std::initializer_list<const char*> k = {"f_C_N",
                                            "f_S_N",
                                            "v_s_mm_per_s",
                                            "theta_apex_deg",
                                            "sigma0_N_per_mm",
                                            "sigma1_Ns_per_mm",
                                            "sigma2_Ns_per_mm",
                                            "z_ba_ratio",
                                            "range"};
    c.keys(f, "frvf", k);
  }
  friction(c, root["gvf"], "gvf", t.gvf);
  friction(c, root["frvf"], "frvf", t.frvf);
  if (const auto g = root["gvf"]) {
    range(c, g["range"], "gvf.range", t.gvf_range);
    t.gvf_blend = c.get(g, "gvf", "blend_mm", t.gvf_blend * 1e3, 1e-3, 0.0, 100.0);
  }
  if (const auto f = root["frvf"]) range(c, f["range"], "frvf.range", t.frvf_range);
  if (const auto d = root["device"]) {
    c.keys(d, "device",
           {"host_force_limit_N", "device_force_limit_N", "arm_ramp_ms", "watchdog_ms",
            "state_timeout_ms"});
    t.force_limit = c.get(d, "device", "host_force_limit_N", t.force_limit, 1.0, 0.0, 30.0);
    t.arm_ramp_s = c.get(d, "device", "arm_ramp_ms", t.arm_ramp_s * 1e3, 1e-3, 0.0, 10000.0);
    h.arm.force_limit =
        c.get(d, "device", "device_force_limit_N", h.arm.force_limit, 1.0, 0.0, 30.0);
    h.arm.watchdog_s = c.get(d, "device", "watchdog_ms", h.arm.watchdog_s * 1e3, 1e-3, 1.0, 1000.0);
    h.state_timeout_s =
        c.get(d, "device", "state_timeout_ms", h.state_timeout_s * 1e3, 1e-3, 1.0, 1000.0);
  }
  if (const auto l = root["loop"]) {
    c.keys(l, "loop", {"rate_hz", "sched_fifo", "priority", "lock_memory", "cpu"});
    h.loop.rate_hz = c.get(l, "loop", "rate_hz", h.loop.rate_hz, 1.0, 10.0, 10000.0);
    h.loop.realtime.fifo = c.flag(l, "loop", "sched_fifo", h.loop.realtime.fifo);
    h.loop.realtime.priority =
        static_cast<int>(c.get(l, "loop", "priority", h.loop.realtime.priority, 1.0, 1.0, 99.0));
    h.loop.realtime.lock_memory = c.flag(l, "loop", "lock_memory", h.loop.realtime.lock_memory);
    h.loop.realtime.cpu =
        static_cast<int>(c.get(l, "loop", "cpu", h.loop.realtime.cpu, 1.0, -1.0, 1023.0));
  }
  return h;
}

}  // namespace ctr::haptics
