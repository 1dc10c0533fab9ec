// Haptics YAML: any file is a configuration or a HapticsConfigError, never a crash.
#include <cstdint>

#include "ctr/haptics/config.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string p = ctr::fuzz::writeTemp(data, size, ".yaml");
  try {
    ctr::haptics::loadHapticsConfig(p);
  } catch (const ctr::haptics::HapticsConfigError&) {
  }
  return 0;
}
