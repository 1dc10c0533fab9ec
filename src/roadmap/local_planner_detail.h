#pragma once
// Internal to ctr_roadmap's local planner files (local_planner.cpp, candidate_index.cpp,
// csr_graph.cpp): the loop over vertices on threads and the angle wrap of the edge box (8).

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>

#include "ctr/core/stop.h"
#include "ctr/core/threads.h"
#include "ctr/core/units.h"
#include "ctr/core/worker_error.h"

namespace ctr::roadmap::detail {

/// Runs f(begin, end) over [first, last) in dynamically handed-out chunks on `threads` threads;
/// a raised stop token (null: none) ends it at the next chunk.
template <class F>
void parallelChunks(std::size_t first, std::size_t last, int threads, std::size_t chunk,
                    const std::atomic<bool>* stop, F f) {
  std::atomic<std::size_t> next{first};
  core::WorkerError error;  // the first exception of any thread, rethrown here after the join
  auto run = [&]() {
    while (!error.failed() && !core::stopRequested(stop)) {
      const std::size_t b = next.fetch_add(chunk);
      if (b >= last) return;
      core::failPoint("roadmap.local_planner");
      f(b, std::min(last, b + chunk));
    }
  };
  core::runOnThreads(core::resolveThreads(threads), error, run);
}

}  // namespace ctr::roadmap::detail
