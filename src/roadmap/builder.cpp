// Vertex sampling on threads: the stages of (5) in blocks over the ledger, journalled, with
// progress reports and a stop token (docs/roadmap.md).
#include "ctr/roadmap/builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "ctr/core/clock.h"
#include "ctr/core/threads.h"
#include "ctr/roadmap/goal.h"

namespace ctr::roadmap {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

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

}  // namespace ctr::roadmap
