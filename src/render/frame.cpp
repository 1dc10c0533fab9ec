// Camera names and the overlay's text.
#include <cmath>
#include <cstdio>

#include "ctr/core/units.h"
#include "ctr/render/frame.h"

namespace ctr::render {

const char* toString(CameraKind kind) {
  switch (kind) {
    case CameraKind::kOverview:
      return "overview";
    case CameraKind::kTip:
      return "tip";
    case CameraKind::kEndoscope:
      return "endoscope";
  }
  return "?";
}

bool parseCamera(const std::string& text, CameraKind* kind) {
  for (CameraKind k : {CameraKind::kOverview, CameraKind::kTip, CameraKind::kEndoscope}) {
    if (text == toString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

std::vector<std::string> overlayLines(const OverlayValues& v) {
  const auto num = [](double x, double scale, const char* fmt) {
    if (!std::isfinite(x)) return std::string("-");
    char b[64];
    std::snprintf(b, sizeof b, fmt, x * scale);
    return std::string(b);
  };
  std::vector<std::string> lines;
  std::string first = v.mode.empty() ? std::string() : "mode " + v.mode;
  if (std::isfinite(v.t_s)) first += (first.empty() ? "" : "   ") + num(v.t_s, 1, "t %.3f s");
  if (!first.empty()) lines.push_back(first);
  lines.push_back("d_col " + num(v.d_col_m, 1e3, "%.2f") + " mm   d_sta " +
                  num(v.d_sta_rad, core::kRadToDeg, "%.1f") + " deg");
  lines.push_back("IK error " + num(v.ik_error_m, 1e3, "%.3f") + " mm   loop " +
                  num(v.loop_hz, 1, "%.0f") + " Hz");
  if (v.targets >= 0) {
    char b[96];
    if (v.target >= 0) {
      std::snprintf(b, sizeof b, "target %d of %d   done %d", v.target + 1, v.targets,
                    v.targets_done);
    } else {
      std::snprintf(b, sizeof b, "targets done %d of %d", v.targets_done, v.targets);
    }
    lines.emplace_back(b);
  }
  return lines;
}

}  // namespace ctr::render
