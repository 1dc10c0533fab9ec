#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): removes every 0x00 from a frame so
// that 0x00 can delimit frames and a receiver resynchronises after any corruption. Allocation
// free: callers pass buffers. Encoded size is at most n + n/254 + 1 (plus the delimiter).

#include <cstddef>
#include <cstdint>

namespace ctr::haptics {

/// Worst-case encoded size of n bytes, without the trailing 0x00 delimiter.
constexpr std::size_t cobsMaxEncoded(std::size_t n) { return n + n / 254 + 1; }

/// Encodes n bytes of `in` into `out` (capacity `cap`), without a delimiter. Returns the encoded
/// length, or 0 when `cap` is too small.
std::size_t cobsEncode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap);

/// Decodes n bytes (no 0x00 inside, no delimiter) into `out` (capacity `cap`). Returns the decoded
/// length, or -1 on a malformed input (a zero byte, a code running past the end, too small cap).
long cobsDecode(const std::uint8_t* in, std::size_t n, std::uint8_t* out, std::size_t cap);

}  // namespace ctr::haptics
