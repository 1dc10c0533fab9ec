#include "ctr/study/study.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "ctr/core/worker_error.h"

namespace ctr::study {
namespace {

struct MetricDef {
  const char* key;
  const char* label;
  const char* unit;
  double (*get)(const session::SessionMetrics&);
};

const MetricDef kMetrics[] = {
    {"duration_s", "i duration", "s",
     [](const session::SessionMetrics& m) { return m.duration_s; }},
    {"tip_travel_m", "ii tip travel", "m",
     [](const session::SessionMetrics& m) { return m.tip_travel_m; }},
    {"setpoint_travel_m", "iii set-point travel", "m",
     [](const session::SessionMetrics& m) { return m.setpoint_travel_m; }},
    {"error_integral_m_min", "iv error integral", "m min",
     [](const session::SessionMetrics& m) { return m.error_integral_m_min; }},
    {"dp_ik_mm", "v dP_IK", "mm", [](const session::SessionMetrics& m) { return m.dp_ik_mm; }},
    {"dt_opt_ms", "vi dt_opt", "ms", [](const session::SessionMetrics& m) { return m.dt_opt_ms; }},
    {"targets_reached", "targets reached", "",
     [](const session::SessionMetrics& m) { return static_cast<double>(m.targets_reached); }},
    {"time_per_target_s", "time per target", "s",
     [](const session::SessionMetrics& m) { return m.time_per_target_s; }},
};

Summary summarise(const std::vector<double>& v) {
  Summary s;
  if (v.empty()) return s;
  s.median = quantile(v, 0.5);
  s.q1 = quantile(v, 0.25);
  s.q3 = quantile(v, 0.75);
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

// Four significant digits for people (results.md); the JSON and CSV keep nine.
std::string short4(double v) {
  if (!std::isfinite(v)) return "-";
  char b[40];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Operator i starts with free mode when i is even, guided when odd (the paper's
// counterbalancing; deterministic operators do not learn, so the order only names the runs).
session::Mode modeOf(int op, int order) {
  const bool free_first = op % 2 == 0;
  return (order == 0) == free_first ? session::Mode::kFree : session::Mode::kGuided;
}

}  // namespace

std::vector<MetricResult> analyse(const std::vector<StudyRun>& runs, int operators) {
  std::vector<MetricResult> out;
  for (const MetricDef& d : kMetrics) {
    MetricResult m;
    m.key = d.key;
    m.label = d.label;
    m.unit = d.unit;
    m.free_values.assign(static_cast<std::size_t>(operators), 0.0);
    m.guided_values.assign(static_cast<std::size_t>(operators), 0.0);
    for (const StudyRun& r : runs) {
      auto& v = r.mode == session::Mode::kFree ? m.free_values : m.guided_values;
      v[static_cast<std::size_t>(r.op)] = d.get(r.metrics);
    }
    m.free = summarise(m.free_values);
    m.guided = summarise(m.guided_values);
    m.test = wilcoxonSignedRank(m.free_values, m.guided_values);
    out.push_back(std::move(m));
  }
  return out;
}

session::SessionConfig operatorSession(const session::SessionConfig& base, session::Mode mode,
                                       std::uint64_t seed, int op, double seconds) {
  session::SessionConfig c = base;
  c.mode = mode;
  c.op = mode == session::Mode::kGuided ? session::OperatorKind::kGuided
                                        : session::OperatorKind::kFree;
  c.seed = seed;
  c.operator_index = op;
  c.seconds = seconds;
  c.deterministic = true;
  return c;
}

StudyResult runStudy(const session::SessionSetup& base, const StudyOptions& o,
                     const StudyProgress& progress) {
  if (!base.roadmap) {
    throw session::SessionConfigError("the study needs a roadmap (guided mode plans on it)");
  }
  if (o.operators < 2) throw session::SessionConfigError("--operators: at least 2");
  const std::string logs = o.out_dir + "/logs";
  std::filesystem::create_directories(logs);
  StudyResult res;
  res.options = o;
  const int total = 2 * o.operators;
  res.runs.resize(static_cast<std::size_t>(total));
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex progress_mutex;
  core::WorkerError error;
  auto work = [&] {
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= total || stop.load() || error.failed()) return;
      StudyRun& r = res.runs[static_cast<std::size_t>(k)];
      r.op = k / 2;
      r.order = k % 2;
      r.mode = modeOf(r.op, r.order);
      const session::SessionConfig c =
          operatorSession(base.config, r.mode, o.seed, r.op, o.seconds);
      session::SessionSetup s = session::buildSetup(c, base);
      char name[64];
      std::snprintf(name, sizeof name, "/op%02d-%s.ctrlog", r.op, session::toString(r.mode));
      r.log = logs + name;
      r.run = session::runDeterministic(s, r.log);
      r.metrics = session::computeMetrics(session::readSessionLog(r.log));
      const int d = done.fetch_add(1) + 1;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!progress(d, total, wall)) stop.store(true);
      }
    }
  };
  const int jobs = std::max(1, std::min(o.jobs, total));
  core::runOnThreads(jobs, error, work);  // rethrows the first session's failure
  if (stop.load()) throw std::runtime_error("study stopped before every session ran");
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.metrics = analyse(res.runs, o.operators);
  return res;
}

void writeResults(const StudyResult& res, const std::string& dir) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir + "/runs.csv");
    csv << "operator,mode,order,targets,targets_reached,targets_given_up,completed";
    for (const MetricDef& d : kMetrics) csv << "," << d.key;
    csv << ",log\n";
    for (const StudyRun& r : res.runs) {
      csv << r.op << "," << session::toString(r.mode) << "," << r.order << "," << r.run.targets
          << "," << r.run.targets_reached << "," << r.run.targets_given_up << ","
          << (r.run.completed ? 1 : 0);
      for (const MetricDef& d : kMetrics) csv << "," << num(d.get(r.metrics));
      csv << "," << r.log << "\n";
    }
    if (!csv) throw std::runtime_error(dir + "/runs.csv: write failed");
  }
  {
    std::ofstream md(dir + "/results.md");
    md << "# Study results\n\n"
       << res.options.operators << " simulated operators (seed " << res.options.seed
       << "), each doing the 13-target task in free and guided mode "
       << "(deterministic sessions, starting mode alternating). Paired Wilcoxon signed-rank "
       << "test, guided against free, two-sided; exact conditional distribution for n <= 25, "
       << "zero differences dropped, ties mid-ranked (docs/study.md).\n\n"
       << "| metric | unit | free median [q1, q3] | guided median [q1, q3] | p | effect "
          "(rank-biserial) "
          "| paper (Fig. 4) |\n|---|---|---|---|---|---|---|\n";
    for (const MetricResult& m : res.metrics) {
      std::string paper = "-";
      if (m.key == "duration_s" || m.key == "tip_travel_m" || m.key == "setpoint_travel_m" ||
          m.key == "error_integral_m_min") {
        paper = "guided better, p < 0.05";
      } else if (m.key == "dp_ik_mm") {
        paper = "0.57 mm (both modes)";
      } else if (m.key == "dt_opt_ms") {
        paper = "not among the significant (i-iv)";
      }
      md << "| " << m.label << " | " << m.unit << " | " << short4(m.free.median) << " ["
         << short4(m.free.q1) << ", " << short4(m.free.q3) << "] | " << short4(m.guided.median)
         << " [" << short4(m.guided.q1) << ", " << short4(m.guided.q3) << "] | " << short4(m.test.p)
         << (m.test.exact ? "" : " (normal)") << " | " << short4(m.test.rank_biserial) << " | "
         << paper << " |\n";
    }
    md << "\nWall time: " << short4(res.wall_s) << " s with " << res.options.jobs << " jobs.\n";
    if (!md) throw std::runtime_error(dir + "/results.md: write failed");
  }
  {
    std::ofstream js(dir + "/results.json");
    js << "{\n  \"operators\": " << res.options.operators << ",\n  \"seed\": " << res.options.seed
       << ",\n  \"wall_s\": " << num(res.wall_s) << ",\n  \"metrics\": {";
    bool first = true;
    auto summary = [](const Summary& s) {
      return "{\"median\": " + num(s.median) + ", \"q1\": " + num(s.q1) + ", \"q3\": " + num(s.q3) +
             ", \"min\": " + num(s.min) + ", \"max\": " + num(s.max) + "}";
    };
    for (const MetricResult& m : res.metrics) {
      js << (first ? "" : ",") << "\n    \"" << m.key << "\": {\"unit\": \"" << m.unit
         << "\", \"free\": " << summary(m.free) << ", \"guided\": " << summary(m.guided)
         << ", \"p\": " << num(m.test.p)
         << ", \"p_exact\": " << (m.test.exact ? num(m.test.p_exact) : "null")
         << ", \"p_normal\": " << num(m.test.p_normal)
         << ", \"effect\": " << num(m.test.rank_biserial)
         << ", \"effect_r\": " << num(m.test.effect_r) << ", \"n_used\": " << m.test.n_used
         << ", \"zeros\": " << m.test.zeros << "}";
      first = false;
    }
    js << "\n  }\n}\n";
    if (!js) throw std::runtime_error(dir + "/results.json: write failed");
  }
}

bool writeBoxPlots(const StudyResult& res, const std::string& dir, std::string& why) {
  // Data: one block per metric (index i), rows "mode_x value" for free (x = 1) and guided (2).
  const std::string data = dir + "/boxplots.dat", script = dir + "/boxplots.gp",
                    png = dir + "/boxplots.png";
  {
    std::ofstream d(data);
    for (std::size_t i = 0; i < 6 && i < res.metrics.size(); ++i) {
      const MetricResult& m = res.metrics[i];
      d << "# " << m.key << "\n";
      for (double v : m.free_values) d << "1 " << num(v) << "\n";
      for (double v : m.guided_values) d << "2 " << num(v) << "\n";
      d << "\n\n";
    }
  }
  {
    std::ofstream g(script);
    g << "# Generated by ctrguide study: the paper's Fig. 4 layout, one panel per metric,\n"
      << "# free (left) and guided (right) boxes. gnuplot " << script << "\n"
      << "set terminal pngcairo noenhanced size 1500,420 font 'DejaVu Sans,10'\n"
      << "set output '" << png << "'\n"
      << "set multiplot layout 1,6 title 'Study: " << res.options.operators
      << " simulated operators, free vs guided (Wilcoxon p)'\n"
      << "set style data boxplot\nset style boxplot outliers pointtype 7\n"
      << "set style fill solid 0.35 border -1\nset boxwidth 0.5\nunset key\n"
      << "set xtics ('free' 1, 'guided' 2)\nset xrange [0.4:2.6]\nset grid ytics\n";
    for (std::size_t i = 0; i < 6 && i < res.metrics.size(); ++i) {
      const MetricResult& m = res.metrics[i];
      char p[32];
      std::snprintf(p, sizeof p, "%.3g", m.test.p);
      g << "set title \"" << m.label << " [" << m.unit << "]\\np = " << p << "\"\n"
        << "plot '" << data << "' index " << i
        << " using (1):($1 == 1 ? $2 : 1/0) lc rgb '#d95f02', '' index " << i
        << " using (2):($1 == 2 ? $2 : 1/0) lc rgb '#1b9e77'\n";
    }
    g << "unset multiplot\n";
  }
  const std::string cmd = "gnuplot '" + script + "' 2>'" + dir + "/boxplots.log'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    why = "gnuplot failed or is missing (exit " + std::to_string(rc) + "; see " + dir +
          "/boxplots.log; install gnuplot-nox)";
    return false;
  }
  return std::filesystem::exists(png);
}

}  // namespace ctr::study
