// The append-only journal that makes a build resumable: its layout, the header and block
// encodings (checksummed with XXH3), replay into the ledger on open.
#include "ctr/roadmap/builder.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <sstream>
#include <stdexcept>

#include <xxhash.h>

#include "ctr/core/write_all.h"

namespace ctr::roadmap {

// Journal layout: "CTRJRNL\0", u32 version, u32 header payload size, u64 XXH3(header payload),
// header payload; then chunks: u32 kind, u32 payload size, u64 XXH3(payload), payload.
namespace {

constexpr char kJournalMagic[8] = {'C', 'T', 'R', 'J', 'R', 'N', 'L', '\0'};
// 2: (5) sampled as a power (SPEC 3, corrected); version-1 journals sampled it as a product.
constexpr std::uint32_t kJournalVersion = 2;
constexpr std::uint32_t kChunkBlock = 1, kChunkWall = 2;

struct Writer {
  std::vector<unsigned char> buf;
  template <class T>
  void put(const T& v) {
    const std::size_t at = buf.size();
    buf.resize(at + sizeof(T));
    std::memcpy(buf.data() + at, &v, sizeof(T));
  }
  void putDoubles(const double* p, int n) {
    for (int i = 0; i < n; ++i) put(p[i]);
  }
};

void append(std::vector<unsigned char>& a, const std::vector<unsigned char>& b) {
  const std::size_t at = a.size();
  a.resize(at + b.size());
  if (!b.empty()) std::memcpy(a.data() + at, b.data(), b.size());
}

struct Reader {
  const unsigned char* p;
  std::size_t left;
  bool ok = true;
  template <class T>
  T get() {
    T v{};
    if (left < sizeof(T)) {
      ok = false;
      return v;
    }
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    left -= sizeof(T);
    return v;
  }
};

}  // namespace

std::vector<unsigned char> encodeJournalHeader(const Journal::Header& h) {
  Writer w;
  w.put(h.robot_hash);
  w.put(h.scene_hash);
  w.put(static_cast<std::uint32_t>(h.dims.num_sections));
  w.put(static_cast<std::uint32_t>(h.dims.num_tubes));
  w.put(static_cast<std::uint32_t>(h.random.seeded));
  w.put(h.random.seed);
  w.put(h.random.block_size);
  for (auto e : h.random.entropy) w.put(e);
  w.put(static_cast<std::uint32_t>(h.stages.size()));
  for (const auto& s : h.stages) {
    w.put(s.gamma);
    w.put(s.count);
    w.put(s.thresholds.d_col);
    w.put(s.thresholds.d_sta);
  }
  return w.buf;
}

bool decodeJournalHeader(const unsigned char* p, std::size_t n, Journal::Header& h) {
  Reader r{p, n};
  h.robot_hash = r.get<std::uint64_t>();
  h.scene_hash = r.get<std::uint64_t>();
  h.dims.num_sections = static_cast<int>(r.get<std::uint32_t>());
  h.dims.num_tubes = static_cast<int>(r.get<std::uint32_t>());
  h.random.seeded = r.get<std::uint32_t>() != 0;
  h.random.seed = r.get<std::uint64_t>();
  h.random.block_size = r.get<std::uint32_t>();
  for (auto& e : h.random.entropy) e = r.get<std::uint32_t>();
  const auto m = r.get<std::uint32_t>();
  if (!r.ok || m > 255) return false;
  h.stages.resize(m);
  for (auto& s : h.stages) {
    s.gamma = r.get<double>();
    s.count = r.get<std::uint64_t>();
    s.thresholds.d_col = r.get<double>();
    s.thresholds.d_sta = r.get<double>();
  }
  return r.ok && r.left == 0;
}

namespace {

std::string describeMismatch(const Journal::Header& a, const Journal::Header& b) {
  std::ostringstream os;
  if (a.robot_hash != b.robot_hash) os << " robot differs;";
  if (a.scene_hash != b.scene_hash) os << " scene/anatomy differs;";
  if (!(a.dims == b.dims)) os << " joint dimensions differ;";
  if (a.random.seeded != b.random.seeded) os << " one is seeded, the other not;";
  if (a.random.seeded && b.random.seeded && a.random.seed != b.random.seed) {
    os << " seed " << a.random.seed << " vs " << b.random.seed << ";";
  }
  if (a.random.block_size != b.random.block_size) os << " block size differs;";
  if (a.stages.size() != b.stages.size()) {
    os << " number of gamma values differs;";
  } else {
    for (std::size_t i = 0; i < a.stages.size(); ++i) {
      const auto &x = a.stages[i], &y = b.stages[i];
      if (x.gamma != y.gamma || x.count != y.count || x.thresholds.d_col != y.thresholds.d_col ||
          x.thresholds.d_sta != y.thresholds.d_sta) {
        os << " stage " << i << " (gamma/count/thresholds) differs;";
      }
    }
  }
  return os.str();
}

bool readAll(int fd, std::vector<unsigned char>& out) {
  struct stat st {};
  if (fstat(fd, &st) != 0) return false;
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < out.size()) {
    ssize_t k = pread(fd, out.data() + got, out.size() - got, static_cast<off_t>(got));
    if (k <= 0) return false;
    got += static_cast<std::size_t>(k);
  }
  return true;
}

}  // namespace

Journal::Journal(const std::string& path, Header& header, BlockLedger& ledger) : path_(path) {
  dims_sections_ = header.dims.num_sections;
  dims_tubes_ = header.dims.num_tubes;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) throw std::runtime_error(path + ": cannot open journal: " + std::strerror(errno));
  std::vector<unsigned char> data;
  if (!readAll(fd_, data)) throw std::runtime_error(path + ": cannot read journal");
  std::size_t valid_end = 0;
  bool have_header = false;
  if (data.size() >= 24 && std::memcmp(data.data(), kJournalMagic, 8) == 0) {
    std::uint32_t version, hsize;
    std::uint64_t hsum;
    std::memcpy(&version, data.data() + 8, 4);
    std::memcpy(&hsize, data.data() + 12, 4);
    std::memcpy(&hsum, data.data() + 16, 8);
    if (version != kJournalVersion) {
      throw std::runtime_error(path + ": journal version " + std::to_string(version) + " is not " +
                               std::to_string(kJournalVersion) + "; delete it to start afresh");
    }
    if (24 + static_cast<std::size_t>(hsize) <= data.size() &&
        XXH3_64bits(data.data() + 24, hsize) == hsum) {
      Header old;
      if (!decodeJournalHeader(data.data() + 24, hsize, old)) {
        throw std::runtime_error(path + ": journal header is malformed; delete it");
      }
      if (!header.random.seeded) header.random.entropy = old.random.entropy;
      const std::string diff = describeMismatch(header, old);
      if (!diff.empty()) {
        throw std::runtime_error(path +
                                 ": an unfinished build with different parameters is "
                                 "saved here (" +
                                 diff.substr(1) +
                                 " ); re-run it with the same options or delete the journal");
      }
      have_header = true;
      valid_end = 24 + hsize;
      // Replay chunks until the first torn or corrupt one.
      std::size_t pos = valid_end;
      while (pos + 16 <= data.size()) {
        std::uint32_t kind, size;
        std::uint64_t sum;
        std::memcpy(&kind, data.data() + pos, 4);
        std::memcpy(&size, data.data() + pos + 4, 4);
        std::memcpy(&sum, data.data() + pos + 8, 8);
        if (pos + 16 + size > data.size()) break;
        const unsigned char* payload = data.data() + pos + 16;
        if (XXH3_64bits(payload, size) != sum) break;
        Reader r{payload, size};
        if (kind == kChunkBlock) {
          BlockResult b;
          if (!decodeBlock(payload, size, header.dims, b)) break;
          if (ledger.submit(std::move(b))) ++replayed_;
        } else if (kind == kChunkWall) {
          const auto stage = r.get<std::uint32_t>();
          const auto secs = r.get<double>();
          if (!r.ok) break;
          ledger.addWall(stage, secs);
        }
        pos += 16 + size;
        valid_end = pos;
      }
    }
  }
  if (!have_header) {
    // New (or unreadable-header) journal: start afresh.
    if (ftruncate(fd_, 0) != 0) throw std::runtime_error(path + ": cannot truncate journal");
    const auto payload = encodeJournalHeader(header);
    Writer w;
    for (char ch : kJournalMagic) w.put(ch);
    w.put(kJournalVersion);
    w.put(static_cast<std::uint32_t>(payload.size()));
    w.put(static_cast<std::uint64_t>(XXH3_64bits(payload.data(), payload.size())));
    append(w.buf, payload);
    core::writeAll(fd_, w.buf.data(), w.buf.size(), path_);
    valid_end = w.buf.size();
  } else if (ftruncate(fd_, static_cast<off_t>(valid_end)) != 0) {
    throw std::runtime_error(path + ": cannot cut the journal's torn tail");
  }
  lseek(fd_, static_cast<off_t>(valid_end), SEEK_SET);
  sync();
}

Journal::~Journal() {
  if (fd_ >= 0) {
    fdatasync(fd_);
    ::close(fd_);
  }
}

void Journal::writeChunk(std::uint32_t kind, const std::vector<unsigned char>& payload) {
  Writer w;
  w.put(kind);
  w.put(static_cast<std::uint32_t>(payload.size()));
  w.put(static_cast<std::uint64_t>(XXH3_64bits(payload.data(), payload.size())));
  append(w.buf, payload);
  core::writeAll(fd_, w.buf.data(), w.buf.size(), path_);  // one write: a crash tears at most this
}

void Journal::appendBlock(const BlockResult& b) {
  writeChunk(kChunkBlock, encodeBlock(b, {dims_sections_, dims_tubes_}));
}

void Journal::appendWall(std::uint32_t stage, double seconds) {
  Writer w;
  w.put(stage);
  w.put(seconds);
  writeChunk(kChunkWall, w.buf);
}

void Journal::sync() { fdatasync(fd_); }

std::vector<unsigned char> encodeBlock(const BlockResult& b, const Dims& dims) {
  Writer w;
  w.put(b.stage);
  w.put(b.block);
  w.put(b.evaluated);
  w.put(b.cpu_s);
  w.put(static_cast<std::uint32_t>(b.vertices.size()));
  for (std::size_t i = 0; i < b.vertices.size(); ++i) {
    const auto& v = b.vertices[i];
    w.put(b.index[i]);
    w.putDoubles(v.phi.data(), dims.num_sections);
    w.putDoubles(v.alpha_tip.data(), dims.num_tubes);
    w.putDoubles(v.alpha_base.data(), dims.num_tubes);
    w.putDoubles(v.tip.data(), 3);
    w.put(v.d_col);
    w.put(v.d_sta);
  }
  return w.buf;
}

bool decodeBlock(const unsigned char* data, std::size_t size, const Dims& dims, BlockResult& b) {
  Reader r{data, size};
  b = BlockResult{};
  b.stage = r.get<std::uint32_t>();
  b.block = r.get<std::uint64_t>();
  b.evaluated = r.get<std::uint32_t>();
  b.cpu_s = r.get<double>();
  const auto m = r.get<std::uint32_t>();
  if (!r.ok || m > b.evaluated || b.stage > 255) return false;
  const std::size_t rec = 4 + 8 * (dims.num_sections + 2 * dims.num_tubes + 3) + 8;
  if (r.left != m * rec) return false;
  for (std::uint32_t i = 0; i < m; ++i) {
    VertexRecord v;
    b.index.push_back(r.get<std::uint32_t>());
    for (int k = 0; k < dims.num_sections; ++k) v.phi[k] = r.get<double>();
    for (int k = 0; k < dims.num_tubes; ++k) v.alpha_tip[k] = r.get<double>();
    for (int k = 0; k < dims.num_tubes; ++k) v.alpha_base[k] = r.get<double>();
    for (int k = 0; k < 3; ++k) v.tip[k] = r.get<double>();
    v.d_col = r.get<float>();
    v.d_sta = r.get<float>();
    v.stage = static_cast<std::uint8_t>(b.stage);
    b.vertices.push_back(v);
  }
  return r.ok;
}

}  // namespace ctr::roadmap
