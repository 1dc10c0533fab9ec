#pragma once
// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), table driven. Written here because no
// Debian package offers it conveniently (it is a dozen lines); check value of "123456789" is
// 0xE3069283. Used by the wire protocol (every frame) and the session log (every block).

#include <cstddef>
#include <cstdint>

namespace ctr::haptics {

/// CRC-32C of n bytes; pass a previous result as `crc` to continue a running checksum.
std::uint32_t crc32c(const void* data, std::size_t n, std::uint32_t crc = 0);

}  // namespace ctr::haptics
