// The `--fault` text of the simulated device: kinds by name, rates, start times, durations.
#include "ctr/haptics/fault_spec.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace ctr::haptics {

const char* toString(FaultKind k) {
  switch (k) {
    case FaultKind::kDrop:
      return "drop";
    case FaultKind::kDuplicate:
      return "dup";
    case FaultKind::kReorder:
      return "reorder";
    case FaultKind::kBitFlip:
      return "flip";
    case FaultKind::kTruncate:
      return "trunc";
    case FaultKind::kStall:
      return "stall";
    case FaultKind::kDisconnect:
      return "disconnect";
    case FaultKind::kVersion:
      return "version";
    case FaultKind::kRxDrop:
      return "rx-drop";
    case FaultKind::kRxBitFlip:
      return "rx-flip";
  }
  return "?";
}

std::vector<FaultSpec> parseFaultSpecs(const std::string& text) {
  std::vector<FaultSpec> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = text.substr(pos, comma - pos);
    pos = comma + 1;
    if (item.empty()) continue;
    const auto bad = [&](const std::string& why) {
      return std::invalid_argument("fault '" + item + "': " + why +
                                   " (expected KIND[:RATE][@START_S][+DURATION_S], KIND one of "
                                   "drop dup reorder flip trunc stall disconnect version rx-drop "
                                   "rx-flip)");
    };
    std::size_t k = item.find_first_of(":@+");
    const std::string kind = item.substr(0, k);
    FaultSpec f;
    bool found = false;
    for (int i = 0; i < kNumFaultKinds; ++i) {
      if (kind == toString(static_cast<FaultKind>(i))) {
        f.kind = static_cast<FaultKind>(i);
        found = true;
      }
    }
    if (!found) throw bad("unknown kind '" + kind + "'");
    while (k != std::string::npos && k < item.size()) {
      const char tag = item[k];
      const std::size_t next = item.find_first_of(":@+", k + 1);
      const std::string num =
          item.substr(k + 1, next == std::string::npos ? std::string::npos : next - k - 1);
      char* end = nullptr;
      const double v = std::strtod(num.c_str(), &end);
      if (num.empty() || end != num.c_str() + num.size() || !std::isfinite(v) || v < 0) {
        throw bad("'" + num + "' is not a non-negative number");
      }
      if (tag == ':') {
        if (v > 1) throw bad("rate must be in [0, 1]");
        f.rate = v;
      } else if (tag == '@') {
        f.start_s = v;
      } else {
        f.duration_s = v;
      }
      k = next;
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace ctr::haptics
