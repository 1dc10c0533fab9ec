// Session log: round trip, CSV export, and a crash (truncated last block, corrupted block)
// loses at most that block.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "../support/temp_dir.h"
#include "ctr/haptics/session_log.h"

using namespace ctr::haptics;

namespace {
std::string tmp(const std::string& name) { return ctr::test_support::uniqueTempPath(name); }
void writeLog(const std::string& path, int n) {
  HapticsLogWriter w(path, "device = test\n", 100);
  for (int i = 0; i < n; ++i) {
    LogRecord r;
    r.tick = i;
    r.t_s = i * 1e-3;
    r.device.p_D = {i * 1e-6, -i * 1e-6, 0.5};
    r.f_D = {0.1, 0.2, -0.3};
    r.mode = 5;
    r.ik_n_q = 6;
    r.ik_q[5] = 1.25;
    w.append(r);
  }
  w.writeSummary("ticks = " + std::to_string(n) + "\n");
}
}  // namespace

TEST(SessionLog, RoundTripAndInfo) {
  const std::string p = tmp("round.ctrlog");
  writeLog(p, 1234);
  SessionLogReader r(p);
  LogRecord rec;
  int n = 0;
  while (r.next(rec)) {
    ASSERT_EQ(rec.tick, static_cast<std::uint64_t>(n));
    ASSERT_DOUBLE_EQ(rec.device.p_D[0], n * 1e-6);
    ASSERT_DOUBLE_EQ(rec.ik_q[5], 1.25);
    ++n;
  }
  EXPECT_EQ(n, 1234);
  const LogInfo info = r.info();
  EXPECT_TRUE(info.clean_end) << info.end_detail;
  EXPECT_EQ(info.version, kLogVersion);
  EXPECT_EQ(info.header_text, "device = test\n");
  EXPECT_EQ(info.summary, "ticks = 1234\n");
  EXPECT_EQ(info.blocks, 14u);  // 13 record blocks (12 full + 1 partial) + summary
  EXPECT_NEAR(info.last_t_s, 1.233, 1e-12);
}

TEST(SessionLog, CrashLosesAtMostTheLastBlock) {
  const std::string p = tmp("crash.ctrlog");
  writeLog(p, 1000);  // 10 full blocks + summary
  struct stat st;
  ASSERT_EQ(stat(p.c_str(), &st), 0);
  // Cut the file in the middle of the 8th block.
  const long block = 20 + 100 * static_cast<long>(logRecordBytes()) + 4;
  const long header = st.st_size - 10 * block - (20 + 13 + 4);
  ASSERT_EQ(truncate(p.c_str(), header + 7 * block + block / 2), 0);
  SessionLogReader r(p);
  const LogInfo info = r.readAll();
  EXPECT_EQ(info.records, 700u);
  EXPECT_FALSE(info.clean_end);
  EXPECT_NE(info.end_detail.find("truncated"), std::string::npos) << info.end_detail;
}

TEST(SessionLog, CorruptBlockIsDetected) {
  const std::string p = tmp("corrupt.ctrlog");
  writeLog(p, 500);
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-(3 * 100 * static_cast<long>(logRecordBytes())), std::ios::end);
    f.put('\x5A');
  }
  SessionLogReader r(p);
  const LogInfo info = r.readAll();
  EXPECT_LT(info.records, 500u);
  EXPECT_GE(info.records, 200u);
  EXPECT_FALSE(info.clean_end);
  EXPECT_NE(info.end_detail.find("CRC"), std::string::npos) << info.end_detail;
}

TEST(SessionLog, CsvExport) {
  const std::string p = tmp("csv.ctrlog"), c = tmp("csv.csv");
  writeLog(p, 250);
  EXPECT_EQ(exportCsv(p, c), 250u);
  std::ifstream in(c);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header.rfind("tick,t_s,latency_s,p_D_x,p_D_y,p_D_z", 0), 0u) << header;
  EXPECT_NE(header.find("ik_q15"), std::string::npos);
  EXPECT_EQ(row.rfind("0,0,0,0,", 0), 0u) << row;
}

TEST(SessionLog, RejectsOtherFiles) {
  const std::string p = tmp("notalog.txt");
  std::ofstream(p) << "hello world, this is not a log at all";
  EXPECT_THROW(SessionLogReader r(p), std::runtime_error);
  EXPECT_THROW(SessionLogReader r(tmp("missing.ctrlog")), std::runtime_error);
}
