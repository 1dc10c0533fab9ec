#include "ctr/roadmap/builder.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <xxhash.h>

#include "ctr/core/clock.h"
#include "ctr/core/threads.h"
#include "ctr/core/write_all.h"
#include "ctr/roadmap/goal.h"

namespace ctr::roadmap {
namespace {

using Clock = std::chrono::steady_clock;

/// CPU time of the calling thread [s] (true core-seconds even on a loaded machine).
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

BlockResult evaluateBlock(const SamplingProblem& problem, SampleEvaluator& evaluator,
                          const RandomParams& random, const StageSpec& spec, std::uint32_t stage,
                          std::uint64_t block) {
  BlockResult r;
  r.stage = stage;
  r.block = block;
  r.evaluated = random.block_size;
  std::mt19937 engine = blockEngine(random, stage, block);
  VertexRecord v;
  v.stage = static_cast<std::uint8_t>(stage);
  const double c0 = threadCpuSeconds();
  for (std::uint32_t i = 0; i < random.block_size; ++i) {
    drawSample(engine, problem, spec.gamma, v.phi.data(), v.alpha_tip.data());
    if (evaluator.evaluate(v.phi.data(), v.alpha_tip.data(), spec.thresholds, v)) {
      r.index.push_back(i);
      r.vertices.push_back(v);
    }
  }
  r.cpu_s = threadCpuSeconds() - c0;
  return r;
}

// ---------------------------------------------------------------------------------------------
BlockLedger::BlockLedger(std::vector<StageSpec> stages, std::uint32_t block_size)
    : stages_(std::move(stages)), st_(stages_.size()), block_size_(block_size) {
  if (block_size_ == 0) throw std::invalid_argument("block size must be positive");
  if (stages_.size() > 255) throw std::invalid_argument("at most 255 gamma stages");
  current_ = 0;
  while (current_ < stages_.size() && stages_[current_].count == 0) {
    st_[current_].complete = true;
    ++current_;
  }
}

BlockLedger::Assignment BlockLedger::next() {
  if (done()) return {};
  Stage& s = st_[current_];
  std::uint64_t b;
  if (!s.requeued.empty()) {
    b = s.requeued.front();
    s.requeued.pop_front();
  } else {
    while (s.results.count(s.next_block) || s.in_flight.count(s.next_block)) ++s.next_block;
    b = s.next_block++;
  }
  s.in_flight.insert(b);
  return {true, static_cast<std::uint32_t>(current_), b};
}

void BlockLedger::requeue(std::uint32_t stage, std::uint64_t block) {
  if (stage >= st_.size()) return;
  Stage& s = st_[stage];
  if (s.in_flight.erase(block) && !s.results.count(block)) s.requeued.push_back(block);
}

void BlockLedger::addWall(std::uint32_t stage, double seconds) {
  if (stage < st_.size()) st_[stage].wall_s += seconds;
}

bool BlockLedger::submit(BlockResult result) {
  if (result.stage >= st_.size()) return false;
  Stage& s = st_[result.stage];
  s.in_flight.erase(result.block);
  if (s.results.count(result.block)) return false;
  s.accepted_all += result.vertices.size();
  s.evaluated_all += result.evaluated;
  s.cpu_s += result.cpu_s;
  const std::uint32_t stage = result.stage;
  s.results.emplace(result.block, std::move(result));
  advancePrefix(stage);
  while (current_ < st_.size() && st_[current_].complete) ++current_;
  return true;
}

void BlockLedger::advancePrefix(std::uint32_t si) {
  Stage& s = st_[si];
  for (auto it = s.results.find(s.prefix_blocks); it != s.results.end() && !s.complete;
       it = s.results.find(s.prefix_blocks)) {
    s.prefix_accepted += it->second.vertices.size();
    ++s.prefix_blocks;
    if (s.prefix_accepted >= stages_[si].count) s.complete = true;
  }
}

std::uint64_t BlockLedger::blocksKnown() const {
  std::uint64_t n = 0;
  for (const auto& s : st_) n += s.results.size();
  return n;
}

VertexSet BlockLedger::assemble(const Dims& dims) const {
  VertexSet out;
  out.dims = dims;
  std::uint64_t total = 0;
  for (std::size_t si = 0; si < st_.size(); ++si) {
    if (st_[si].complete) total += stages_[si].count;
  }
  out.reserve(total);
  for (std::size_t si = 0; si < st_.size(); ++si) {
    const Stage& s = st_[si];
    if (!s.complete) continue;
    std::uint64_t left = stages_[si].count;
    for (std::uint64_t b = 0; b < s.prefix_blocks && left > 0; ++b) {
      for (const auto& v : s.results.at(b).vertices) {
        if (left == 0) break;
        out.append(v);
        --left;
      }
    }
  }
  return out;
}

std::vector<StageStats> BlockLedger::stats() const {
  std::vector<StageStats> out;
  for (std::size_t si = 0; si < st_.size(); ++si) {
    const Stage& s = st_[si];
    StageStats st;
    st.gamma = stages_[si].gamma;
    st.thresholds = stages_[si].thresholds;
    st.target = stages_[si].count;
    st.wall_s = s.wall_s;
    st.cpu_s = s.cpu_s;
    if (s.complete) {
      // Samples up to and including the last kept vertex, in block order.
      std::uint64_t left = stages_[si].count;
      for (std::uint64_t b = 0; b < s.prefix_blocks; ++b) {
        const BlockResult& r = s.results.at(b);
        if (r.vertices.size() >= left) {
          st.evaluated += left == 0 ? 0 : r.index[left - 1] + 1;
          st.accepted += left;
          break;
        }
        st.evaluated += r.evaluated;
        st.accepted += r.vertices.size();
        left -= r.vertices.size();
      }
    } else {
      st.accepted = s.accepted_all;
      st.evaluated = s.evaluated_all;
    }
    out.push_back(st);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
SamplingOutcome sampleVertices(const SamplingProblem& problem, const std::vector<StageSpec>& stages,
                               RandomParams& random, const SamplingOptions& options) {
  SamplingOutcome out;
  BlockLedger ledger(stages, random.block_size);
  std::unique_ptr<Journal> journal;
  if (!options.journal_path.empty()) {
    Journal::Header h{problem.robot_hash, problem.scene_hash, problem.dims, random, stages};
    journal = std::make_unique<Journal>(options.journal_path, h, ledger);
    random = h.random;
    out.blocks_resumed = journal->blocksReplayed();
  }
  int threads = core::resolveThreads(options.threads);
  std::mutex mu;
  std::atomic<bool> failed{false};
  std::string error;
  const auto t0 = Clock::now();
  auto worker = [&]() {
    try {
      auto evaluator = problem.make_evaluator();
      while (true) {
        BlockLedger::Assignment a;
        StageSpec spec;
        {
          std::lock_guard<std::mutex> lock(mu);
          if ((options.stop && options.stop->load()) || failed) return;
          a = ledger.next();
          if (!a.valid) return;
          spec = ledger.stages()[a.stage];
        }
        BlockResult r = evaluateBlock(problem, *evaluator, random, spec, a.stage, a.block);
        std::lock_guard<std::mutex> lock(mu);
        if (journal) journal->appendBlock(r);
        ledger.submit(std::move(r));
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mu);
      if (!failed) error = e.what();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);

  // Supervisor: progress, journal sync, wall-time accounting per stage.
  auto last_sync = Clock::now();
  auto last_tick = Clock::now();
  // Samples already in the ledger (replayed from a journal) are not this run's rate.
  std::uint64_t last_eval = 0;
  {
    std::lock_guard<std::mutex> lock(mu);
    for (std::uint32_t k = 0; k < stages.size(); ++k) last_eval += ledger.evaluatedSoFar(k);
  }
  double rate = 0;
  std::uint32_t tick_stage = 0;
  auto account = [&](bool final) {
    std::lock_guard<std::mutex> lock(mu);
    const double dt = core::secondsSince(last_tick);
    last_tick = Clock::now();
    ledger.addWall(tick_stage, dt);
    if (journal) {
      journal->appendWall(tick_stage, dt);
      if (final || core::secondsSince(last_sync) >= options.sync_interval_s) {
        journal->sync();
        last_sync = Clock::now();
      }
    }
    const std::uint32_t s =
        ledger.done() ? static_cast<std::uint32_t>(stages.size()) - 1 : ledger.currentStage();
    std::uint64_t eval = 0;
    for (std::uint32_t k = 0; k < stages.size(); ++k) eval += ledger.evaluatedSoFar(k);
    const double inst = dt > 0 ? static_cast<double>(eval - last_eval) / dt : 0;
    rate = rate == 0 ? inst : 0.7 * rate + 0.3 * inst;
    last_eval = eval;
    tick_stage = ledger.done() ? s : ledger.currentStage();
    if (options.progress && !stages.empty()) {
      Progress p;
      p.stage = s;
      p.num_stages = static_cast<std::uint32_t>(stages.size());
      p.gamma = stages[s].gamma;
      p.accepted = std::min<std::uint64_t>(ledger.acceptedSoFar(s), stages[s].count);
      p.target = stages[s].count;
      p.evaluated = ledger.evaluatedSoFar(s);
      p.elapsed_s = core::secondsSince(t0);
      p.samples_per_s = rate;
      p.final = final;
      // ETA: remaining vertices of this stage at its acceptance, later stages unknown unless
      // done: estimate them with the current stage's acceptance (a lower bound is not known).
      const double acc = p.evaluated ? static_cast<double>(ledger.acceptedSoFar(s)) /
                                           static_cast<double>(p.evaluated)
                                     : 0;
      if (acc > 0 && rate > 0) {
        double left = static_cast<double>(p.target - p.accepted);
        for (std::size_t k = s + 1; k < stages.size(); ++k)
          left += static_cast<double>(stages[k].count);
        p.eta_s = ledger.done() ? 0 : left / acc / rate;
      }
      options.progress(p);
    }
  };
  // The supervisor's own failures (journal write, progress callback) stop the workers and are
  // rethrown once they are joined: destroying a running std::thread would std::terminate.
  try {
    while (true) {
      bool finished;
      {
        std::lock_guard<std::mutex> lock(mu);
        finished = ledger.done() || failed || (options.stop && options.stop->load());
      }
      if (finished) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (core::secondsSince(last_tick) >= options.progress_interval_s) account(false);
    }
  } catch (const std::exception& e) {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (!failed) error = e.what();
      failed = true;
    }
    for (auto& t : pool) t.join();
    throw std::runtime_error("sampling failed: " + error);
  }
  for (auto& t : pool) t.join();
  account(true);
  if (failed) throw std::runtime_error("sampling failed: " + error);
  out.complete = ledger.done();
  out.wall_s = core::secondsSince(t0);
  out.stats = ledger.stats();
  if (out.complete) out.vertices = ledger.assemble(problem.dims);
  return out;
}

// ---------------------------------------------------------------------------------------------
namespace {
std::string duration(double s) {
  char buf[64];
  if (s < 0) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(s / 60) % 60);
  }
  return buf;
}
}  // namespace

std::string formatProgress(const Progress& p) {
  const double frac =
      p.target ? static_cast<double>(p.accepted) / static_cast<double>(p.target) : 1;
  const int width = 20;
  const int fill = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(fill), '#');
  bar.resize(width, '.');
  char buf[256];
  const double acc =
      p.evaluated ? 100.0 * static_cast<double>(p.accepted) / static_cast<double>(p.evaluated) : 0;
  std::snprintf(
      buf, sizeof buf, "gamma %.2f (%u/%u) [%s] %llu/%llu  %.1fk samples/s  accept %.3f%%  ETA %s",
      p.gamma, p.stage + 1, p.num_stages, bar.c_str(), static_cast<unsigned long long>(p.accepted),
      static_cast<unsigned long long>(p.target), p.samples_per_s / 1e3, acc,
      duration(p.eta_s).c_str());
  return buf;
}

std::string formatSummary(const std::vector<StageStats>& stats) {
  std::ostringstream os;
  os << "gamma_phi   accepted /   target    evaluated   acceptance   time[s]   cpu[s]   "
        "samples/core-s\n";
  char buf[256];
  for (const auto& s : stats) {
    // The goal-biased stage's evaluations are its walk and cluster steps.
    if (isGoalStage(s)) {
      os << "     goal";
    } else {
      std::snprintf(buf, sizeof buf, "%9.2f", s.gamma);
      os << buf;
    }
    std::snprintf(buf, sizeof buf, " %10llu / %8llu %12llu %11.3f%% %9.1f %8.1f %12.0f\n",
                  static_cast<unsigned long long>(s.accepted),
                  static_cast<unsigned long long>(s.target),
                  static_cast<unsigned long long>(s.evaluated), 100.0 * s.acceptance(), s.wall_s,
                  s.cpu_s, s.cpu_s > 0 ? static_cast<double>(s.evaluated) / s.cpu_s : 0.0);
    os << buf;
  }
  return os.str();
}

}  // namespace ctr::roadmap
