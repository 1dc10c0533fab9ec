#pragma once
// Error hand-over from worker threads to their owner (docs/architecture.md "Errors in
// threads"). No thread of CTRGuide ends the process with an uncaught exception: each catches
// at its top, hands the exception to its owner through a WorkerError (first error kept, a stop
// flag raised for its siblings), and the owner stops the work and rethrows or reports it.
//
// failPoint(name): a test hook that throws when armed (tests call armFailPoint, end-to-end
// tests set CTR_FAIL_POINTS=name[,name]). Disarmed it costs one relaxed atomic load; it is
// never placed in the 1 kHz tick.

#include <atomic>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace ctr::core {

/// The first exception of a group of threads, for their owner.
class WorkerError {
 public:
  /// From a worker's catch block: keeps the first exception and raises failed().
  void capture() noexcept {
    std::lock_guard<std::mutex> lock(mu_);
    if (!first_) first_ = std::current_exception();
    failed_.store(true, std::memory_order_release);
  }
  /// Whether a worker failed (also the siblings' stop flag).
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  /// Owner, after joining: rethrows the first exception, if any.
  void rethrow() const {
    std::exception_ptr e;
    {
      std::lock_guard<std::mutex> lock(mu_);
      e = first_;
    }
    if (e) std::rethrow_exception(e);
  }
  /// The first exception's what() (empty if none).
  std::string message() const {
    try {
      rethrow();
    } catch (const std::exception& e) {
      return e.what();
    } catch (...) {
      return "unknown exception";
    }
    return {};
  }

 private:
  mutable std::mutex mu_;
  std::exception_ptr first_;
  std::atomic<bool> failed_{false};
};

/// Runs f() on `threads` threads (the calling thread is one of them), joins them all, then
/// rethrows the first exception any of them threw. f should poll `error.failed()` to stop early.
template <class F>
void runOnThreads(int threads, WorkerError& error, F f) {
  auto guarded = [&]() noexcept {
    try {
      f();
    } catch (...) {
      error.capture();
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(guarded);
  guarded();
  for (auto& t : pool) t.join();
  error.rethrow();
}

namespace detail {
struct FailPoints {
  std::atomic<int> armed{0};
  std::mutex mu;
  std::set<std::string> names;
  FailPoints() {
    if (const char* env = std::getenv("CTR_FAIL_POINTS")) {
      std::string s = env;
      std::size_t at = 0;
      while (at <= s.size()) {
        const std::size_t comma = s.find(',', at);
        const std::string name = s.substr(at, comma == std::string::npos ? comma : comma - at);
        if (!name.empty()) names.insert(name);
        if (comma == std::string::npos) break;
        at = comma + 1;
      }
      armed.store(static_cast<int>(names.size()));
    }
  }
};
inline FailPoints& failPoints() {
  static FailPoints f;
  return f;
}
}  // namespace detail

/// Arms (true) or disarms a fail point (tests).
inline void armFailPoint(const std::string& name, bool on = true) {
  auto& f = detail::failPoints();
  std::lock_guard<std::mutex> lock(f.mu);
  if (on)
    f.names.insert(name);
  else
    f.names.erase(name);
  f.armed.store(static_cast<int>(f.names.size()));
}

/// Throws std::runtime_error("injected failure: <name>") when that point is armed.
inline void failPoint(const char* name) {
  auto& f = detail::failPoints();
  if (f.armed.load(std::memory_order_relaxed) == 0) return;
  bool hit;
  {
    std::lock_guard<std::mutex> lock(f.mu);
    hit = f.names.count(name) != 0;
  }
  if (hit) throw std::runtime_error(std::string("injected failure: ") + name);
}

}  // namespace ctr::core
