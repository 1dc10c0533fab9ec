#pragma once
// Faults of the simulated device's link (docs/haptics.md): what can go wrong on the wire, and
// the `--fault` text that schedules it (`KIND[:RATE][@START_S][+DURATION_S]`, comma separated).

#include <cstdint>
#include <string>
#include <vector>

namespace ctr::haptics {

enum class FaultKind : std::uint8_t {
  kDrop,
  kDuplicate,
  kReorder,
  kBitFlip,
  kTruncate,
  kStall,
  kDisconnect,
  kVersion,
  kRxDrop,     ///< frames received from the host are lost ("rx-drop")
  kRxBitFlip,  ///< frames received from the host get one bit flipped ("rx-flip")
};
constexpr int kNumFaultKinds = static_cast<int>(FaultKind::kRxBitFlip) + 1;
const char* toString(FaultKind k);

/// One fault: `KIND[:RATE][@START_S][+DURATION_S]`, e.g. `drop:0.5@2+1`, `stall@3+0.1`,
/// `disconnect@2+0.5` (comes back after 0.5 s; no duration: never). Rate: probability per frame
/// for the per-frame faults (default 1). Times in device seconds since start.
struct FaultSpec {
  FaultKind kind = FaultKind::kDrop;
  double rate = 1.0;
  double start_s = 0.0;
  double duration_s = -1.0;  ///< < 0: until the end
};
/// Parses a comma-separated list of faults; throws std::invalid_argument naming the bad item.
std::vector<FaultSpec> parseFaultSpecs(const std::string& text);

}  // namespace ctr::haptics
