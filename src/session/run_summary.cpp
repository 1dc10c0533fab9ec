#include "run_summary.h"

#include <sstream>

namespace ctr::session {

void fillRunResult(const SessionEngine& e, RunResult& r) {
  r.targets = static_cast<int>(e.targets().size());
  r.targets_reached = e.targetsReached();
  r.targets_given_up = e.targetsGivenUp();
  r.faults = e.faults();
  r.ticks = e.tick();
  r.duration_s = e.time();
  r.first_path_m = e.firstPathLength();
  r.completed = r.targets > 0 && r.targets_reached == r.targets;
}

std::string summaryText(const RunResult& r) {
  std::ostringstream s;
  s.precision(17);
  s << "targets = " << r.targets << "\ntargets_reached = " << r.targets_reached
    << "\ntargets_given_up = " << r.targets_given_up << "\nfaults = " << r.faults
    << "\nduration_s = " << r.duration_s << "\nticks = " << r.ticks
    << "\ncompleted = " << (r.completed ? 1 : 0) << "\nstopped = " << (r.stopped ? 1 : 0) << "\n";
  return s.str();
}

}  // namespace ctr::session
