#pragma once
// Haptics configuration (config/haptics/default.yaml). The file speaks millimetres, degrees
// and newtons (`sigma0_N_per_mm`, `theta_apex_deg`); everything here is SI.

#include <string>

#include "ctr/haptics/device.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/tick.h"

namespace ctr::haptics {

struct HapticsConfig {
  TickConfig tick;                 ///< mapping, GVF/FRVF friction, ranges, host force limit
  ArmRequest arm;                  ///< device watchdog and force limit
  double state_timeout_s = 0.005;  ///< host watchdog
  LoopConfig loop;
};

/// Loads a haptics YAML file; every key is optional (defaults as in HapticsConfig). Throws
/// std::runtime_error naming the file, the key and what was expected.
HapticsConfig loadHapticsConfig(const std::string& path);
/// The project's default file: <source>/config/haptics/default.yaml (CTR_SOURCE_DIR).
std::string defaultHapticsConfigPath();

}  // namespace ctr::haptics
