#pragma once
// Haptics configuration (config/haptics/default.yaml). The file speaks millimetres, degrees
// and newtons (`sigma0_N_per_mm`, `theta_apex_deg`); everything here is SI.

#include <stdexcept>
#include <string>
#include <string_view>

#include "ctr/core/bad_input.h"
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

/// A haptics file that cannot be used: unreadable, not YAML, an unknown key (a typo would
/// silently keep the default), a wrong type or a value out of range. what() reads
/// "<file>[:line]: <key>: <expectation>" on one line (as config::ConfigError for robot files).
class HapticsConfigError : public std::runtime_error, public core::BadInput {
 public:
  HapticsConfigError(const std::string& file, int line, const std::string& key,
                     const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  std::string file_, key_;
  int line_ = 0;
};

/// Loads a haptics YAML file; every key is optional (defaults as in HapticsConfig), unknown
/// keys are refused. Throws HapticsConfigError naming the file, line, key and expectation.
HapticsConfig loadHapticsConfig(const std::string& path);
/// The same from YAML text; `name` stands for the file in messages.
HapticsConfig loadHapticsConfigText(const std::string& text, const std::string& name);
/// A file's text (what a session log keeps); HapticsConfigError when unreadable.
std::string readHapticsConfigFile(const std::string& path);
/// config/haptics/default.yaml as it was when this library was built (embedded, so an installed
/// ctrguide needs no source tree), and its parsed form.
std::string_view defaultHapticsConfigText();
HapticsConfig defaultHapticsConfig();

}  // namespace ctr::haptics
