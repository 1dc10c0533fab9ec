#pragma once
// What a finished session reports, shared by the deterministic run, replay and the real-time
// session (module-private): the RunResult of an engine and the summary block's common keys.

#include <string>

#include "ctr/session/engine.h"
#include "ctr/session/session.h"

namespace ctr::session {

/// Sets targets, reached, given up, faults, ticks, duration and completed from the engine's
/// task (log and stopped are the caller's).
void fillRunResult(const SessionEngine& e, RunResult& r);

/// The summary block's keys every session writes ("key = value" lines, each ending in '\n').
std::string summaryText(const RunResult& r);

}  // namespace ctr::session
