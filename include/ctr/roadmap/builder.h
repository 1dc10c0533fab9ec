#pragma once
// Vertex sampling on threads (and the building blocks the MPI coordinator reuses): block
// evaluation, the block ledger that hands out blocks dynamically and assembles accepted
// vertices in block order, and the append-only journal that makes builds resumable.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ctr/roadmap/sampler.h"
#include "ctr/roadmap/types.h"

namespace ctr::roadmap {

/// What one block of samples produced.
struct BlockResult {
  std::uint32_t stage = 0;
  std::uint64_t block = 0;
  std::uint32_t evaluated = 0;         ///< samples evaluated (the block size)
  double cpu_s = 0;                    ///< evaluator thread CPU time [s]
  std::vector<std::uint32_t> index;    ///< index of each accepted sample in the block
  std::vector<VertexRecord> vertices;  ///< accepted samples, in index order
};

/// Evaluates block `block` of stage `stage`: draws RandomParams::block_size samples from the
/// block's own stream and keeps those that pass (7).
BlockResult evaluateBlock(const SamplingProblem& problem, SampleEvaluator& evaluator,
                          const RandomParams& random, const StageSpec& spec, std::uint32_t stage,
                          std::uint64_t block);

/// Hands out blocks stage after stage and decides when a stage is complete: when the
/// contiguous prefix of finished blocks 0..b holds at least `count` accepted vertices. The
/// stage's vertices are the first `count` accepted in block order, so a seeded build gives the
/// same vertices however the blocks were spread over workers. Not thread safe (lock it).
class BlockLedger {
 public:
  BlockLedger(std::vector<StageSpec> stages, std::uint32_t block_size);

  struct Assignment {
    bool valid = false;  ///< false: every stage is complete
    std::uint32_t stage = 0;
    std::uint64_t block = 0;
  };
  /// Next block to evaluate (marks it in flight).
  Assignment next();
  /// Records a finished block; false if it was already known (duplicate) or unknown stage.
  bool submit(BlockResult result);
  /// Puts an in-flight block back (its worker was lost).
  void requeue(std::uint32_t stage, std::uint64_t block);
  /// Adds wall time to a stage (resumed runs carry theirs in the journal).
  void addWall(std::uint32_t stage, double seconds);

  bool done() const { return current_ >= stages_.size(); }
  std::uint32_t currentStage() const { return static_cast<std::uint32_t>(current_); }
  const std::vector<StageSpec>& stages() const { return stages_; }
  /// Accepted vertices so far in stage s (all finished blocks) and samples evaluated.
  std::uint64_t acceptedSoFar(std::uint32_t s) const { return st_[s].accepted_all; }
  std::uint64_t evaluatedSoFar(std::uint32_t s) const { return st_[s].evaluated_all; }
  std::uint64_t blocksKnown() const;

  /// The schedule's vertices (complete stages only), stage after stage, in block order.
  VertexSet assemble(const Dims& dims) const;
  /// Table IV statistics per stage (evaluated = samples up to the last kept vertex).
  std::vector<StageStats> stats() const;

 private:
  struct Stage {
    std::map<std::uint64_t, BlockResult> results;
    std::set<std::uint64_t> in_flight;
    std::deque<std::uint64_t> requeued;
    std::uint64_t next_block = 0;
    std::uint64_t prefix_blocks = 0;  ///< blocks 0..prefix_blocks-1 all finished
    std::uint64_t prefix_accepted = 0;
    std::uint64_t accepted_all = 0, evaluated_all = 0;
    double wall_s = 0, cpu_s = 0;
    bool complete = false;
  };
  void advancePrefix(std::uint32_t s);
  std::vector<StageSpec> stages_;
  std::vector<Stage> st_;
  std::uint32_t block_size_;
  std::size_t current_ = 0;
};

/// Append-only journal FILE.journal beside the output: a header naming the build (identity,
/// dimensions, random parameters, schedule), then checksummed chunks (finished blocks, wall
/// time). A crash or SIGKILL loses only chunks not yet written (blocks are written as they
/// finish; fdatasync every sync interval). A torn or corrupt tail is cut off on reopening.
class Journal {
 public:
  struct Header {
    std::uint64_t robot_hash = 0, scene_hash = 0;
    Dims dims;
    RandomParams random;
    std::vector<StageSpec> stages;
  };
  /// Opens `path` for appending. If it exists and matches `header` (for an unseeded build the
  /// journal's entropy is adopted into header.random), its blocks are replayed into ledger;
  /// if it does not match, throws std::runtime_error saying what differs.
  Journal(const std::string& path, Header& header, BlockLedger& ledger);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  void appendBlock(const BlockResult& r);
  void appendWall(std::uint32_t stage, double seconds);
  void sync();
  std::uint64_t blocksReplayed() const { return replayed_; }
  const std::string& path() const { return path_; }

 private:
  void writeChunk(std::uint32_t kind, const std::vector<unsigned char>& payload);
  std::string path_;
  int fd_ = -1;
  int dims_sections_ = 0, dims_tubes_ = 0;
  std::uint64_t replayed_ = 0;
};

/// Wire/journal encoding of a finished block (dims give the record layout).
std::vector<unsigned char> encodeBlock(const BlockResult& block, const Dims& dims);
/// Decodes; false for a malformed payload.
bool decodeBlock(const unsigned char* data, std::size_t size, const Dims& dims, BlockResult& out);
/// Encoding of a journal header (also the coordinator's configuration message).
std::vector<unsigned char> encodeJournalHeader(const Journal::Header& header);
bool decodeJournalHeader(const unsigned char* data, std::size_t size, Journal::Header& out);

/// Progress snapshot passed to the progress callback.
struct Progress {
  std::uint32_t stage = 0, num_stages = 0;
  double gamma = 0;
  std::uint64_t accepted = 0, target = 0, evaluated = 0;
  double elapsed_s = 0;      ///< this run
  double samples_per_s = 0;  ///< recent rate
  double eta_s = -1;         ///< remaining for the whole schedule, -1 unknown
  bool final = false;
};
using ProgressFn = std::function<void(const Progress&)>;

/// Options of threaded sampling.
struct SamplingOptions {
  int threads = 0;               ///< 0: all cores
  std::string journal_path;      ///< empty: no journal (not resumable)
  double sync_interval_s = 1.0;  ///< fdatasync period of the journal
  double progress_interval_s = 0.5;
  ProgressFn progress;                      ///< called from the calling thread
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to stop early
};

struct SamplingOutcome {
  bool complete = false;  ///< every stage reached its count (false: stopped)
  VertexSet vertices;
  std::vector<StageStats> stats;
  double wall_s = 0;  ///< this run
  std::uint64_t blocks_resumed = 0;
};

/// Samples the schedule on threads. `random` may have its entropy replaced by the journal's.
SamplingOutcome sampleVertices(const SamplingProblem& problem, const std::vector<StageSpec>& stages,
                               RandomParams& random, const SamplingOptions& options);

/// Formats a progress line: stage, vertices, rate, acceptance, ETA.
std::string formatProgress(const Progress& p);
/// Table IV-style summary: gamma, target, accepted, evaluated, acceptance %, time, rate.
std::string formatSummary(const std::vector<StageStats>& stats);

}  // namespace ctr::roadmap
