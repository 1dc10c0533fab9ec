// Block evaluation (one block of samples through the evaluator, timed in thread CPU seconds) and
// the ledger that hands blocks out, takes results back in any order and assembles accepted
// vertices in block order (threads here; MPI ranks in mpi_main.cpp).
#include "ctr/roadmap/builder.h"

#include <ctime>

#include <algorithm>
#include <stdexcept>

namespace ctr::roadmap {

namespace {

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

}  // namespace ctr::roadmap
