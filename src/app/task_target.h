#pragma once
// The one rule for naming a task target on the command line (`ik`, `plan`, `render`
// --target-index): targets are numbered 1..N in the scene's order, as the paper, the scene
// files and `scene check` number them. Not a library API.

#include <cstddef>
#include <limits>
#include <string>

namespace ctr::app {

/// The value a --target-index option holds when it was not given.
inline constexpr int kTargetNotGiven = std::numeric_limits<int>::min();

/// The 0-based index of task target `number` (1..count); UsageError naming `flag` otherwise.
std::size_t taskTargetIndex(const std::string& flag, int number, std::size_t count);

}  // namespace ctr::app
