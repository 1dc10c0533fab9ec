// Roadmap files: fast open (header, table, small sections, CSR offsets), then full verify and
// the accessors a planner uses. With the first byte odd, the harness rewrites the section,
// table and header checksums so that mutations reach the structure checks behind them.
#include <cstdint>
#include <cstring>
#include <vector>

#include <xxhash.h>

#include "ctr/roadmap/roadmap.h"
#include "fuzz_util.h"

namespace {
void fixChecksums(std::vector<std::uint8_t>& b) {
  if (b.size() < 128) return;
  std::uint32_t n;
  std::memcpy(&n, b.data() + 20, 4);
  if (n > 64 || 128 + std::uint64_t{n} * 32 > b.size()) return;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint8_t* e = b.data() + 128 + 32 * i;
    std::uint64_t off, sz;
    std::memcpy(&off, e + 8, 8);
    std::memcpy(&sz, e + 16, 8);
    if (off > b.size() || sz > b.size() - off) continue;
    const std::uint64_t h = XXH3_64bits(b.data() + off, sz);
    std::memcpy(e + 24, &h, 8);
  }
  const std::uint64_t t = XXH3_64bits(b.data() + 128, std::size_t{n} * 32);
  std::memcpy(b.data() + 56, &t, 8);
  const std::uint64_t size = b.size();
  std::memcpy(b.data() + 24, &size, 8);
  std::memset(b.data() + 64, 0, 8);
  const std::uint64_t hh = XXH3_64bits(b.data(), 128);
  std::memcpy(b.data() + 64, &hh, 8);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::vector<std::uint8_t> b(data + 1, data + size);
  if (data[0] & 1) fixChecksums(b);
  const std::string p = ctr::fuzz::writeTemp(b.data(), b.size(), ".ctrmap");
  using ctr::roadmap::Roadmap;
  try {
    ctr::roadmap::OpenOptions fast;
    fast.verify = false;
    auto r = Roadmap::open(p, {}, fast);
    (void)r->numVertices();
    r->verify();  // throws on anything the fast open did not check
    (void)r->vertexSet();
    for (std::size_t v = 0; v < r->numVertices(); ++v) {
      const auto nb = r->neighbours(v);
      for (std::size_t k = 0; k < nb.size; ++k) (void)r->tip(nb.ids[k]);
    }
  } catch (const ctr::roadmap::RoadmapFileError&) {
  }
  return 0;
}
