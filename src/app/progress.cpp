#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace ctr::app {

ProgressLine::ProgressLine(std::string what, bool enabled)
    : what_(std::move(what)),
      enabled_(enabled),
      tty_(::isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void ProgressLine::update(double done, double total) {
  if (!enabled_ || !(total > 0)) return;
  done_ = done;
  total_ = total;
  const auto now = std::chrono::steady_clock::now();
  const double frac = std::min(1.0, done / total);
  const int decile = static_cast<int>(frac * 10);
  if (tty_ ? now - last_ < std::chrono::milliseconds(250) : decile == last_decile_) return;
  last_ = now;
  last_decile_ = decile;
  const double el = std::chrono::duration<double>(now - start_).count();
  const double eta = frac > 0 ? el * (1 - frac) / frac : 0;
  const int bar = static_cast<int>(frac * 30);
  std::fprintf(stderr, "%s%s [%.*s%*s] %5.1f %%  %.1f x real time  ETA %.0f s%s", tty_ ? "\r" : "",
               what_.c_str(), bar, "==============================", 30 - bar, "", 100 * frac,
               el > 0 ? done / el : 0.0, eta, tty_ ? "" : "\n");
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::finish() {
  if (!enabled_ || !drawn_) return;
  const double el =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s: done, %.1f s of %.1f in %.1f s wall%s\n", tty_ ? "\r" : "",
               what_.c_str(), done_, total_, el, tty_ ? "                    " : "");
}

}  // namespace ctr::app
