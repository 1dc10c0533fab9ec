// ctrguide: the CTRGuide command line. Sub-commands live in src/app/cmd_*.cpp.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "command_registry.h"

int main(int argc, char** argv) {
  CLI::App app{"CTRGuide: safe guidance of unstable concentric tube robots"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ctrguide 0.1.0");
  ctr::app::setupCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const ctr::app::UsageError& e) {
    std::fprintf(stderr, "error: %s\n", e.message.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return ctr::app::exitCode();
}
