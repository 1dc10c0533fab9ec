// Roadmap build journals: the build's own header (synthetic problem, seeded) followed by the
// fuzzed chunk stream, replayed into a ledger; the journal is then cut at its last good chunk.
// With the first byte odd the chunk checksums are rewritten, so mutations reach decodeBlock.
// Inputs starting with an even byte are taken whole (header included).
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <xxhash.h>

#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/synthetic.h"
#include "fuzz_util.h"

using namespace ctr::roadmap;

namespace {
Journal::Header header() {
  static const SamplingProblem problem = syntheticProblem();
  Journal::Header h;
  h.robot_hash = problem.robot_hash;
  h.scene_hash = problem.scene_hash;
  h.dims = problem.dims;
  h.random.seeded = true;
  h.random.seed = 7;
  h.random.block_size = 64;
  h.stages = makeSchedule({0.5, 1.0}, 200, {});
  return h;
}

/// The journal a fresh build writes first (its own header, whatever the format version).
const std::vector<std::uint8_t>& prefix() {
  static const std::vector<std::uint8_t> bytes = [] {
    const std::string p = ctr::fuzz::writeTemp(nullptr, 0, ".journal0");
    {
      Journal::Header h = header();
      BlockLedger ledger(h.stages, h.random.block_size);
      Journal j(p, h, ledger);
    }
    std::vector<std::uint8_t> b;
    if (FILE* f = std::fopen(p.c_str(), "rb")) {
      int c;
      while ((c = std::fgetc(f)) != EOF) b.push_back(static_cast<std::uint8_t>(c));
      std::fclose(f);
    }
    return b;
  }();
  return bytes;
}

void fixChunks(std::vector<std::uint8_t>& b, std::size_t at) {
  while (at + 16 <= b.size()) {
    std::uint32_t size;
    std::memcpy(&size, b.data() + at + 4, 4);
    if (at + 16 + std::uint64_t{size} > b.size()) return;
    const std::uint64_t sum = XXH3_64bits(b.data() + at + 16, size);
    std::memcpy(b.data() + at + 8, &sum, 8);
    at += 16 + size;
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::vector<std::uint8_t> b;
  if (data[0] & 1) {
    b = prefix();
    const std::size_t at = b.size();
    b.insert(b.end(), data + 1, data + size);
    fixChunks(b, at);
  } else {
    b.assign(data + 1, data + size);
  }
  const std::string p = ctr::fuzz::writeTemp(b.data(), b.size(), ".journal");
  try {
    Journal::Header h = header();
    BlockLedger ledger(h.stages, h.random.block_size);
    Journal j(p, h, ledger);
    (void)ledger.stats();
    if (ledger.done()) (void)ledger.assemble(h.dims);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
