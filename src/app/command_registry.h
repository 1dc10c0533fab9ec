#pragma once
// Sub-command registry of the ctrguide executable. Each src/app/cmd_<name>.cpp registers its
// sub-commands with a static CommandRegistrar, so modules add commands without editing main.cpp.
// Exit codes: 0 success, 1 runtime failure, 2 bad input (one-line reason on stderr).

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace CLI {
class App;
}

namespace ctr::app {

/// Adds sub-commands to the root app. Called once at start-up, in registration order.
using CommandSetup = std::function<void(CLI::App& root)>;

/// Static-initialisation hook: `static CommandRegistrar r("fk", [](CLI::App& app) {...});`
struct CommandRegistrar {
  CommandRegistrar(const char* name, CommandSetup setup);
};

/// Thrown by commands for bad user input: main prints the message and exits with code 2.
struct UsageError {
  std::string message;
};

/// Runs every registered setup on root (main.cpp).
void setupCommands(CLI::App& root);

/// Parses "1.5,2,3" into numbers; throws UsageError naming the flag on malformed input.
std::vector<double> parseList(const std::string& flag, const std::string& text);

/// parseList, checked to hold `expected` values, each multiplied by `scale` (to SI units). The
/// message names the flag and what a value is (`what`, e.g. "one per tube, innermost first").
Eigen::VectorXd parseVector(const std::string& flag, const std::string& text, int expected,
                            const std::string& what, double scale);

/// The sub-command's exit code, set by its callback (CLI11 callbacks return void).
int& exitCode();

}  // namespace ctr::app
