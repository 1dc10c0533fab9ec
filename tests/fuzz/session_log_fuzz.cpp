// Logs (every version the readers know: 1 and 2, haptics and session logs with their events):
// reading a file to its end, record by record and whole with its events, never crashes and never
// allocates more than the file holds. With the first byte odd, the
// harness rewrites the header and block CRCs so that mutations reach the block parser.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "ctr/haptics/crc32c.h"
#include "ctr/haptics/log_file.h"
#include "ctr/session/session_log.h"
#include "fuzz_util.h"

namespace {
void fixCrcs(std::vector<std::uint8_t>& b) {
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  auto put = [&](std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); };
  if (b.size() < 32) return;
  const std::uint64_t text = u32(24);
  std::size_t at = 28 + text;
  if (text > b.size() || at + 4 > b.size()) return;
  put(at, ctr::haptics::crc32c(b.data(), at));
  at += 4;
  while (at + 20 <= b.size()) {
    const std::uint64_t bytes = u32(at + 16);
    if (at + 20 + bytes + 4 > b.size()) return;
    put(at + 20 + bytes, ctr::haptics::crc32c(b.data() + at, 20 + bytes));
    at += 20 + bytes + 4;
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::vector<std::uint8_t> b(data + 1, data + size);
  if (data[0] & 1) fixCrcs(b);
  const std::string p = ctr::fuzz::writeTemp(b.data(), b.size(), ".ctrlog");
  try {
    ctr::haptics::LogReader r(p);
    r.readAll();
  } catch (const std::runtime_error&) {
  }
  try {
    const ctr::session::SessionLog log = ctr::session::readLog(p);
    (void)log;
  } catch (const std::runtime_error&) {
  }
  return 0;
}
