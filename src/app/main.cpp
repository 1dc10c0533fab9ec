// ctrguide: the CTRGuide command line. Sub-commands live in src/app/cmd_*.cpp.
// Exit codes: 0 success, 1 runtime failure, 2 bad input; the reason is one line on stderr.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "ctr/core/bad_input.h"

namespace {
/// Messages may carry newlines (a library's multi-line what()): one line on stderr.
std::string oneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"CTRGuide: safe guidance of unstable concentric tube robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("ctrguide ") + CTR_VERSION);
  ctr::app::setupCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "error: %s (see --help)\n", oneLine(e.what()).c_str());
    return 2;
  } catch (const ctr::app::UsageError& e) {
    std::fprintf(stderr, "error: %s\n", oneLine(e.message).c_str());
    return 2;
  } catch (const ctr::core::BadInput& b) {  // a configuration file the user gave: bad input
    const auto* e = dynamic_cast<const std::exception*>(&b);
    std::fprintf(stderr, "error: %s\n", oneLine(e ? e->what() : "bad input").c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", oneLine(e.what()).c_str());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "error: unknown failure\n");
    return 1;
  }
  return ctr::app::exitCode();
}
