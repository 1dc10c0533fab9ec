#pragma once
// A progress line on stderr for long commands (session, replay, study): percentage, rate and
// ETA, redrawn in place on a terminal at most 4 times a second, one line per 10 % otherwise.
// App-only (printing for people).

#include <chrono>
#include <string>

namespace ctr::app {

class ProgressLine {
 public:
  explicit ProgressLine(std::string what, bool enabled = true);
  /// done of total (units: what the caller counts, e.g. session seconds).
  void update(double done, double total);
  /// Ends the line (prints the final state once).
  void finish();

 private:
  std::string what_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
  int last_decile_ = -1;
  bool drawn_ = false;
  double done_ = 0, total_ = 0;
};

}  // namespace ctr::app
