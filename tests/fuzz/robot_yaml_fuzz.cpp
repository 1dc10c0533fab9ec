// Robot YAML (config): any text is a model or a ConfigError, never a crash.
#include <cstdint>
#include <string>

#include "ctr/config/robot_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    ctr::config::loadRobotText(text, "fuzz.yaml");
  } catch (const ctr::config::ConfigError&) {
  }
  return 0;
}
