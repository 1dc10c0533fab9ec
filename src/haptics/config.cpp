#include "ctr/haptics/config.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace ctr::haptics {
namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Ctx {
  std::string file;
  double get(const YAML::Node& n, const std::string& section, const std::string& key, double dflt,
             double scale, double lo, double hi) const {
    const YAML::Node v = n[key];
    if (!v) return dflt;
    double x;
    try {
      x = v.as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(file + ": " + section + "." + key + ": expected a number");
    }
    if (!std::isfinite(x) || x < lo || x > hi) {
      throw std::runtime_error(file + ": " + section + "." + key + ": " + std::to_string(x) +
                               " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return x * scale;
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
  if (p.f_s < p.f_c) throw std::runtime_error(c.file + ": " + name + ": f_S_N must be >= f_C_N");
  if (p.f_c <= 0) throw std::runtime_error(c.file + ": " + name + ": f_C_N must be > 0");
}

void range(const Ctx& c, const YAML::Node& n, const std::string& name, ConstraintRange& r) {
  if (!n) return;
  r.d_full = c.get(n, name, "full_mm", r.d_full * 1e3, 1e-3, 0.0, 1000.0);
  r.d_max = c.get(n, name, "max_mm", r.d_max * 1e3, 1e-3, 0.0, 1000.0);
  if (r.d_max <= r.d_full) throw std::runtime_error(c.file + ": " + name + ": max_mm <= full_mm");
}
}  // namespace

std::string defaultHapticsConfigPath() {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  return std::string(src ? src : CTR_HAPTICS_SOURCE_DIR) + "/config/haptics/default.yaml";
}

HapticsConfig loadHapticsConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  const Ctx c{path};
  HapticsConfig h;
  TickConfig& t = h.tick;
  if (const auto m = root["mapping"]) {
    t.mapping.scale = c.get(m, "mapping", "scale", t.mapping.scale, 1.0, 1e-3, 1e3);
    if (const auto o = m["offset_mm"]) {
      if (!o.IsSequence() || o.size() != 3) {
        throw std::runtime_error(path + ": mapping.offset_mm: expected [x, y, z]");
      }
      for (int i = 0; i < 3; ++i) t.mapping.offset_W[i] = o[i].as<double>() * 1e-3;
    }
  }
  friction(c, root["gvf"], "gvf", t.gvf);
  friction(c, root["frvf"], "frvf", t.frvf);
  if (const auto g = root["gvf"]) {
    range(c, g["range"], "gvf.range", t.gvf_range);
    t.gvf_blend = c.get(g, "gvf", "blend_mm", t.gvf_blend * 1e3, 1e-3, 0.0, 100.0);
  }
  if (const auto f = root["frvf"]) range(c, f["range"], "frvf.range", t.frvf_range);
  if (const auto d = root["device"]) {
    t.force_limit = c.get(d, "device", "host_force_limit_N", t.force_limit, 1.0, 0.0, 30.0);
    t.arm_ramp_s = c.get(d, "device", "arm_ramp_ms", t.arm_ramp_s * 1e3, 1e-3, 0.0, 10000.0);
    h.arm.force_limit =
        c.get(d, "device", "device_force_limit_N", h.arm.force_limit, 1.0, 0.0, 30.0);
    h.arm.watchdog_s = c.get(d, "device", "watchdog_ms", h.arm.watchdog_s * 1e3, 1e-3, 1.0, 1000.0);
    h.state_timeout_s =
        c.get(d, "device", "state_timeout_ms", h.state_timeout_s * 1e3, 1e-3, 1.0, 1000.0);
  }
  if (const auto l = root["loop"]) {
    h.loop.rate_hz = c.get(l, "loop", "rate_hz", h.loop.rate_hz, 1.0, 10.0, 10000.0);
    if (l["sched_fifo"]) h.loop.realtime.fifo = l["sched_fifo"].as<bool>();
    h.loop.realtime.priority =
        static_cast<int>(c.get(l, "loop", "priority", h.loop.realtime.priority, 1.0, 1.0, 99.0));
    if (l["lock_memory"]) h.loop.realtime.lock_memory = l["lock_memory"].as<bool>();
    h.loop.realtime.cpu =
        static_cast<int>(c.get(l, "loop", "cpu", h.loop.realtime.cpu, 1.0, -1.0, 1023.0));
  }
  return h;
}

}  // namespace ctr::haptics
