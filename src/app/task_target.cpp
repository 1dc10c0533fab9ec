#include "task_target.h"

#include "command_registry.h"

namespace ctr::app {

std::size_t taskTargetIndex(const std::string& flag, int number, std::size_t count) {
  if (count == 0) throw UsageError{flag + ": the scene has no task targets"};
  if (number < 1 || static_cast<std::size_t>(number) > count) {
    throw UsageError{flag + ": targets are numbered 1.." + std::to_string(count) +
                     " (the scene has " + std::to_string(count) + "); got " +
                     std::to_string(number)};
  }
  return static_cast<std::size_t>(number - 1);
}

}  // namespace ctr::app
