// Session logs: log info / log export (and log metrics, session logs v2).
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "command_registry.h"
#include "ctr/haptics/session_log.h"

namespace ctr::app {
namespace {

const CommandRegistrar kRegisterLog("log", [](CLI::App& root) {
  CLI::App* log = root.add_subcommand("log", "Haptic session logs (.ctrlog)");
  log->require_subcommand(1);
  auto info_file = std::make_shared<std::string>();
  CLI::App* info = log->add_subcommand("info",
                                       "Version, header, records, duration, summary, "
                                       "and whether the log ends cleanly");
  info->add_option("FILE", *info_file, "session log")->required();
  info->callback([info_file] {
    haptics::SessionLogReader r(*info_file);
    const haptics::LogInfo i = r.readAll();
    std::printf("file: %s\nformat version: %u\nrecord bytes: %u\nstarted (unix): %.3f\n",
                info_file->c_str(), i.version, i.record_bytes, i.start_unix_s);
    std::printf("%s", i.header_text.c_str());
    std::printf("blocks: %llu\nrecords: %llu\nduration: %.3f s\n",
                static_cast<unsigned long long>(i.blocks),
                static_cast<unsigned long long>(i.records), i.last_t_s - i.first_t_s);
    std::printf("end: %s\n", i.clean_end ? "clean" : i.end_detail.c_str());
    if (!i.summary.empty()) std::printf("summary:\n%s", i.summary.c_str());
    exitCode() = i.clean_end ? 0 : 1;
  });
  auto ex_file = std::make_shared<std::string>(), ex_csv = std::make_shared<std::string>();
  CLI::App* ex = log->add_subcommand("export", "Writes every record as CSV (SI units)");
  ex->add_option("FILE", *ex_file, "session log")->required();
  ex->add_option("--csv", *ex_csv, "output CSV file")->required();
  ex->callback([ex_file, ex_csv] {
    const auto rows = haptics::exportCsv(*ex_file, *ex_csv);
    std::printf("%llu rows -> %s\n", static_cast<unsigned long long>(rows), ex_csv->c_str());
  });
});

}  // namespace
}  // namespace ctr::app
