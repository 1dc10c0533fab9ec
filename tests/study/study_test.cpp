// A 2-operator study on the fixture roadmap with short sessions (CI): every output file is
// written, the runs are paired (each operator in both modes, starting modes alternating), the
// statistics are the Wilcoxon test of the runs' own metrics, and the box-plot PNG exists when
// gnuplot is installed. Release suite only (scene generation, 4 sessions).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "ctr/study/study.h"

namespace ctr::study {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(Study, TwoOperatorsYieldEveryOutputFile) {
  const char* src = std::getenv("CTR_SOURCE_DIR");
  session::SessionConfig c;
  c.roadmap_path = std::string(src ? src : CTR_SOURCE_DIR) + "/tests/data/default-core.rmap";
  c.mode = session::Mode::kGuided;
  const session::SessionSetup base = session::buildSetup(c);
  StudyOptions o;
  o.operators = 2;
  o.seed = 3;
  o.seconds = 8;
  o.jobs = 2;
  o.out_dir = (std::filesystem::temp_directory_path() / ("ctr_study_" + std::to_string(::getpid())))
                  .string();
  int calls = 0;
  const StudyResult r = runStudy(base, o, [&](int done, int total, double) {
    ++calls;
    EXPECT_LE(done, total);
    return true;
  });
  EXPECT_EQ(calls, 4);
  ASSERT_EQ(r.runs.size(), 4u);
  // Operator 0 starts free, operator 1 guided; each does both.
  EXPECT_EQ(r.runs[0].mode, session::Mode::kFree);
  EXPECT_EQ(r.runs[1].mode, session::Mode::kGuided);
  EXPECT_EQ(r.runs[2].mode, session::Mode::kGuided);
  EXPECT_EQ(r.runs[3].mode, session::Mode::kFree);
  for (const StudyRun& run : r.runs) {
    EXPECT_TRUE(std::filesystem::exists(run.log)) << run.log;
    EXPECT_NEAR(run.metrics.duration_s, run.run.duration_s, 1e-9);
  }
  // The statistics are those of the runs' metrics.
  const MetricResult& dur = r.metrics.front();
  EXPECT_EQ(dur.key, "duration_s");
  EXPECT_EQ(dur.free_values[0], r.runs[0].metrics.duration_s);
  EXPECT_EQ(dur.guided_values[1], r.runs[2].metrics.duration_s);
  writeResults(r, o.out_dir);
  for (const char* f : {"runs.csv", "results.md", "results.json"}) {
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/" + f)) << f;
  }
  const std::string json = slurp(o.out_dir + "/results.json");
  for (const char* key : {"\"operators\": 2", "\"metrics\"", "\"duration_s\"", "\"free\"",
                          "\"guided\"", "\"p\"", "\"effect\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " missing in\n" << json;
  }
  std::string why_traj;
  if (writeTrajectories(r, o.out_dir, 0, why_traj)) {
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/trajectory_free.png"));
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/trajectory_guided.png"));
  } else {
    std::printf("no trajectory pictures: %s\n", why_traj.c_str());
  }
  std::string why;
  if (!writeBoxPlots(r, o.out_dir, why)) {
    GTEST_SKIP() << "box plots not drawn: " << why;
  }
  EXPECT_GT(std::filesystem::file_size(o.out_dir + "/boxplots.png"), 1000u);
  std::filesystem::remove_all(o.out_dir);
}

}  // namespace
}  // namespace ctr::study
