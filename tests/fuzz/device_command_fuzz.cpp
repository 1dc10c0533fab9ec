// The device's command parser (the simulated device's firmware logic): arbitrary host bytes,
// then device ticks. Its state must stay within its rules (forces within the limit).
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "ctr/haptics/sim_device.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ctr::haptics::SimDeviceOptions o;
  o.trace_capacity = 0;
  ctr::haptics::SimulatedDevice dev(o);
  // Feed in a few pieces so that frames split across reads are exercised.
  std::size_t at = 0;
  int piece = 0;
  while (at < size) {
    const std::size_t n = std::min<std::size_t>(size - at, 1 + (data[at] % 97));
    dev.feedHostBytes(data + at, n, 1 + piece++ % 3);
    at += n;
  }
  const auto st = dev.stats();
  if (!(st.force_D.norm() <= o.force_limit * (1 + 1e-9))) std::abort();
  return 0;
}
