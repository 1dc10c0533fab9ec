#include "ctr/haptics/cobs.h"

namespace ctr::haptics {

std::size_t cobsEncode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) {
  if (cap < cobsMaxEncoded(n)) return 0;
  std::size_t code_at = 0;  // where the current block's code byte goes
  std::size_t o = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    } else {
      out[o++] = in[i];
      if (++code == 0xFF && i + 1 < n) {
        out[code_at] = code;
        code_at = o++;
        code = 1;
      }
    }
  }
  if (code_at < o) out[code_at] = code;
  return o;
}

long cobsDecode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap) {
  std::size_t i = 0, o = 0;
  while (i < n) {
    const std::uint8_t code = in[i++];
    if (code == 0) return -1;
    for (std::uint8_t k = 1; k < code; ++k) {
      if (i >= n || in[i] == 0 || o >= cap) return -1;
      out[o++] = in[i++];
    }
    if (code != 0xFF && i < n) {
      if (o >= cap) return -1;
      out[o++] = 0;
    }
  }
  return static_cast<long>(o);
}

}  // namespace ctr::haptics
