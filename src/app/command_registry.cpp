#include "command_registry.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <utility>

#include <CLI/CLI.hpp>

namespace ctr::app {
namespace {
std::vector<std::pair<std::string, CommandSetup>>& registry() {
  static std::vector<std::pair<std::string, CommandSetup>> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(const char* name, CommandSetup setup) {
  registry().emplace_back(name, std::move(setup));
}

void setupCommands(CLI::App& root) {
  for (auto& [name, setup] : registry()) setup(root);
}

int& exitCode() {
  static int code = 0;
  return code;
}

std::vector<double> parseList(const std::string& flag, const std::string& text) {
  std::vector<double> out;
  std::size_t pos = 0;
  if (text.empty()) throw UsageError{flag + ": expected a comma-separated list of numbers, got ''"};
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    std::string item =
        text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    errno = 0;
    double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || errno == ERANGE || !std::isfinite(v)) {
      throw UsageError{flag + ": '" + item + "' is not a finite number (in '" + text + "')"};
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

Eigen::VectorXd parseVector(const std::string& flag, const std::string& text, int expected,
                            const std::string& what, double scale) {
  const std::vector<double> v = parseList(flag, text);
  if (static_cast<int>(v.size()) != expected) {
    throw UsageError{flag + ": expected " + std::to_string(expected) + " values (" + what +
                     "), got " + std::to_string(v.size())};
  }
  Eigen::VectorXd out(expected);
  for (int i = 0; i < expected; ++i) out[i] = v[i] * scale;
  return out;
}

}  // namespace ctr::app
