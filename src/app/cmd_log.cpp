// Logs: log info / log export of any log (haptics or session, version 1 or 2), log metrics of a
// session log.
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "cmd_fk.h"
#include "command_registry.h"
#include "ctr/haptics/log_file.h"
#include "ctr/haptics/log_record.h"
#if defined(CTR_APP_HAS_SESSION)
#include "ctr/session/metrics.h"
#include "ctr/session/session_log.h"
#define CTR_HAVE_SESSION_LOG 1
#endif

namespace ctr::app {
namespace {

const CommandRegistrar kRegisterLog("log", [](CLI::App& root) {
  CLI::App* log = root.add_subcommand("log", "Logs (.ctrlog): haptics and session logs");
  log->require_subcommand(1);
  auto info_file = std::make_shared<std::string>();
  CLI::App* info = log->add_subcommand("info",
                                       "Version, header, records, duration, summary, "
                                       "and whether the log ends cleanly");
  info->add_option("FILE", *info_file, "log file")->required();
  info->callback([info_file] {
#if defined(CTR_HAVE_SESSION_LOG)
    const session::SessionLog l = session::readLog(*info_file);
    const haptics::LogInfo& i = l.info;
    const bool session_log = session::isSessionLog(l);
    std::printf("file: %s\nformat version: %u (%s)\nrecord bytes: %u\nstarted (unix): %.3f%s\n",
                info_file->c_str(), i.version, session_log ? "session log" : "haptics log",
                i.record_bytes, i.start_unix_s,
                i.start_unix_s == 0 ? " (deterministic: no wall clock)" : "");
    for (const auto& [k, v] : l.header) std::printf("%s = %s\n", k.c_str(), v.c_str());
    for (const auto& [k, v] : l.sections) {
      std::printf("section %s: %zu bytes\n", k.c_str(), v.size());
    }
    std::printf("blocks: %llu\nrecords: %llu\nevents: %zu\nduration: %.3f s\n",
                static_cast<unsigned long long>(i.blocks),
                static_cast<unsigned long long>(i.records), l.events.size(),
                i.last_t_s - i.first_t_s);
#else
    haptics::LogReader r(*info_file);
    const haptics::LogInfo i = r.readAll();
    std::printf("file: %s\nformat version: %u (haptics log)\nrecord bytes: %u\n"
                "started (unix): %.3f\n",
                info_file->c_str(), i.version, i.record_bytes, i.start_unix_s);
    std::printf("%s", i.header_text.c_str());
    std::printf("blocks: %llu\nrecords: %llu\nduration: %.3f s\n",
                static_cast<unsigned long long>(i.blocks),
                static_cast<unsigned long long>(i.records), i.last_t_s - i.first_t_s);
#endif
    std::printf("end: %s\n", i.clean_end ? "clean" : i.end_detail.c_str());
    if (!i.summary.empty()) std::printf("summary:\n%s", i.summary.c_str());
    exitCode() = i.clean_end ? 0 : 1;
  });
  auto ex_file = std::make_shared<std::string>(), ex_csv = std::make_shared<std::string>();
  CLI::App* ex = log->add_subcommand("export", "Writes every record as CSV (SI units)");
  ex->add_option("FILE", *ex_file, "log file")->required();
  ex->add_option("--csv", *ex_csv, "output CSV file")->required();
  auto ex_events = std::make_shared<std::string>();
  ex->add_option("--events", *ex_events, "session logs: also write the events as CSV");
  ex->callback([ex_file, ex_csv, ex_events] {
#if defined(CTR_HAVE_SESSION_LOG)
    const auto rows = session::exportSessionCsv(session::readLog(*ex_file), *ex_csv, *ex_events);
#else
    if (!ex_events->empty()) throw UsageError{"--events: this build reads no session events"};
    const auto rows = haptics::exportCsv(*ex_file, *ex_csv);
#endif
    std::printf("%llu rows -> %s\n", static_cast<unsigned long long>(rows), ex_csv->c_str());
  });

#if defined(CTR_HAVE_SESSION_LOG)
  auto m_file = std::make_shared<std::string>();
  auto m_json = std::make_shared<bool>(false);
  CLI::App* met = log->add_subcommand(
      "metrics", "The paper's metrics i-vi of a session log, targets reached, time per target");
  met->add_option("FILE", *m_file, "session log")->required();
  met->add_flag("--json", *m_json, "print JSON");
  met->callback([m_file, m_json] {
    session::SessionLog l;
    try {
      l = session::readSessionLog(*m_file);
    } catch (const std::runtime_error& e) {
      throw UsageError{e.what()};
    }
    const session::SessionMetrics m = session::computeMetrics(l);
    if (*m_json) {
      std::printf("{\n  \"log\": %s,\n%s\n}\n", jsonString(*m_file).c_str(),
                  session::metricsJson(m).c_str());
      return;
    }
    std::printf("i   duration            %10.3f s\n", m.duration_s);
    std::printf("ii  tip travel          %10.2f mm\n", m.tip_travel_m * 1e3);
    std::printf("iii set-point travel    %10.2f mm\n", m.setpoint_travel_m * 1e3);
    std::printf("iv  error integral      %10.4g m min\n", m.error_integral_m_min);
    std::printf("v   dP_IK               %10.4f mm (%ld of %ld ticks in the workspace)\n",
                m.dp_ik_mm, m.workspace_ticks, m.ticks);
    std::printf("vi  dt_opt              %10.3f ms\n", m.dt_opt_ms);
    std::printf("targets reached         %d of %d, %.2f s per target\n", m.targets_reached,
                m.targets, m.time_per_target_s);
  });
#endif
});

}  // namespace
}  // namespace ctr::app
