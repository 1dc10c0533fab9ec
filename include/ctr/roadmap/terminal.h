#pragma once
// The terminal side of the roadmap build commands, shared by `ctrguide roadmap build`
// (src/app/cmd_roadmap.cpp) and ctrguide-mpi (src/roadmap/mpi_main.cpp): the progress line and
// the phase messages on stderr. For programs only: the roadmap library never includes this
// header; it reports through the request's callbacks and never prints (the programs also own
// the signal handlers: core::stopOnSignals()).

#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "ctr/roadmap/build.h"

namespace ctr::roadmap {

/// Progress printer for stderr: a redrawn line on a terminal, a line every 10 s otherwise.
inline ProgressFn stderrProgress() {
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last = std::make_shared<double>(-1e9);
  return [tty, last](const Progress& p) {
    const std::string line = formatProgress(p);
    if (tty) {
      std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), p.final ? "\n" : "");
    } else if (p.final || p.elapsed_s - *last >= 10.0) {
      *last = p.elapsed_s;
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  };
}

/// The request's progress and phase messages on stderr, unless quiet.
inline void printBuildProgress(BuildRequest& request, bool quiet) {
  if (quiet) return;
  request.progress = stderrProgress();
  request.log = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
}

}  // namespace ctr::roadmap
