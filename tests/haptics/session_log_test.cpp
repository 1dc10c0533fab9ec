// The log file: round trip, CSV export, a crash (truncated last block, corrupted block) loses at
// most that block, and version 1 files (written until 2026-12-25) are read into today's record.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "../support/temp_dir.h"
#include "ctr/haptics/crc32c.h"
#include "ctr/haptics/log_file.h"

using namespace ctr::haptics;

namespace {
std::string tmp(const std::string& name) { return ctr::test_support::uniqueTempPath(name); }
void writeLog(const std::string& path, int n) {
  LogWriter w(path, "device = test\n", 100);
  for (int i = 0; i < n; ++i) {
    LogRecord r;
    r.tick = i;
    r.t_s = i * 1e-3;
    r.device.p_D = {i * 1e-6, -i * 1e-6, 0.5};
    r.f_D = {0.1, 0.2, -0.3};
    r.haptic_mode = 5;
    r.n_q = 6;
    r.ik_q[5] = 1.25;
    w.append(r);
  }
  w.writeSummary("ticks = " + std::to_string(n) + "\n");
}
}  // namespace

TEST(SessionLog, RoundTripAndInfo) {
  const std::string p = tmp("round.ctrlog");
  writeLog(p, 1234);
  LogReader r(p);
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
  LogReader r(p);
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
  LogReader r(p);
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
  EXPECT_THROW(LogReader r(p), std::runtime_error);
  EXPECT_THROW(LogReader r(tmp("missing.ctrlog")), std::runtime_error);
}

namespace {
// A v1 file written by hand from its documented layout (log_file.h, log_v1.cpp's list as it was
// in the v1 writer): header, one block of records, a summary. An independent writer: it does not
// use the reader's field list.
template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  const std::size_t n = b.size();
  b.resize(n + sizeof(T));
  std::memcpy(b.data() + n, &v, sizeof(T));
}
void putBlock(std::vector<std::uint8_t>& f, std::uint16_t type, std::uint32_t index,
              std::uint32_t count, const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> b;
  put(b, std::uint32_t{0x314B4C42});
  put(b, type);
  put(b, std::uint16_t{0});
  put(b, index);
  put(b, count);
  put(b, static_cast<std::uint32_t>(payload.size()));
  b.insert(b.end(), payload.begin(), payload.end());
  put(b, crc32c(b.data(), b.size()));
  f.insert(f.end(), b.begin(), b.end());
}
void writeV1ByHand(const std::string& path, int n) {
  std::vector<std::uint8_t> f = {'C', 'T', 'R', 'H', 'L', 'O', 'G', '1'};
  const std::string text = "device = hand\n";
  put(f, std::uint32_t{1});
  put(f, std::uint32_t{392});
  put(f, 1.5e9);
  put(f, static_cast<std::uint32_t>(text.size()));
  f.insert(f.end(), text.begin(), text.end());
  put(f, crc32c(f.data(), f.size()));
  std::vector<std::uint8_t> recs;
  for (int i = 0; i < n; ++i) {
    put(recs, std::uint64_t(i));                           // tick
    put(recs, i * 1e-3);                                   // t_s
    put(recs, 2e-6);                                       // latency_s
    for (double x : {0.01 * i, 0.02, 0.03}) put(recs, x);  // p_D
    for (double x : {0.1, 0.2, 0.3}) put(recs, x);         // v_D
    put(recs, std::uint32_t{3});                           // buttons
    put(recs, std::uint32_t{33});                          // device_status
    put(recs, std::uint32_t(100 + i));                     // device_seq
    put(recs, std::uint32_t{9});                           // mode
    put(recs, std::uint32_t{2});                           // fault
    for (double x : {1.0, 2.0, 3.0}) put(recs, x);         // p_W
    for (double x : {4.0, 5.0, 6.0}) put(recs, x);         // f_D
    for (double x : {7.0, 8.0, 9.0}) put(recs, x);         // f_gvf_D
    for (double x : {10.0, 11.0, 12.0}) put(recs, x);      // f_frvf_D
    put(recs, 0.004);                                      // d_path
    put(recs, 0.005);                                      // d_wall
    put(recs, std::uint64_t{77});                          // ik_seq
    for (double x : {13.0, 14.0, 15.0}) put(recs, x);      // ik_tip_W
    put(recs, std::int32_t{5});                            // ik_n_q
    for (int j = 0; j < 16; ++j) put(recs, 0.5 * j);       // ik_q
    put(recs, 0.25);                                       // ik_cost
    put(recs, 0.002);                                      // ik_d_col
    put(recs, 0.3);                                        // ik_d_sta
  }
  putBlock(f, 1, 0, static_cast<std::uint32_t>(n), recs);
  const std::string sum = "ticks = 3\n";
  putBlock(f, 2, 1, 1, std::vector<std::uint8_t>(sum.begin(), sum.end()));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
}
}  // namespace

TEST(LogV1, AHandWrittenV1FileReadsIntoTodaysRecord) {
  const std::string p = tmp("hand_v1.ctrlog");
  writeV1ByHand(p, 3);
  LogReader r(p);
  EXPECT_EQ(r.info().version, 1u);
  EXPECT_EQ(r.info().record_bytes, 392u);
  LogRecord x;
  int n = 0;
  while (r.next(x)) {
    EXPECT_EQ(x.tick, static_cast<std::uint64_t>(n));
    EXPECT_DOUBLE_EQ(x.t_s, n * 1e-3);
    EXPECT_DOUBLE_EQ(x.latency_s, 2e-6);
    EXPECT_DOUBLE_EQ(x.device.p_D[0], 0.01 * n);
    EXPECT_DOUBLE_EQ(x.device.v_D[2], 0.3);
    EXPECT_EQ(x.device.buttons, 3u);
    EXPECT_EQ(x.device.status, 33u);
    EXPECT_EQ(x.device.seq, 100u + static_cast<unsigned>(n));
    EXPECT_EQ(x.haptic_mode, 9u);
    EXPECT_EQ(x.fault, 2u);
    EXPECT_DOUBLE_EQ(x.p_W[2], 3.0);
    EXPECT_DOUBLE_EQ(x.f_D[0], 4.0);
    EXPECT_DOUBLE_EQ(x.f_gvf_D[1], 8.0);
    EXPECT_DOUBLE_EQ(x.f_frvf_D[2], 12.0);
    EXPECT_DOUBLE_EQ(x.d_path, 0.004);
    EXPECT_DOUBLE_EQ(x.d_wall, 0.005);
    EXPECT_DOUBLE_EQ(x.ik_tip_W[1], 14.0);
    EXPECT_EQ(x.n_q, 5);
    EXPECT_DOUBLE_EQ(x.ik_q[15], 7.5);
    EXPECT_DOUBLE_EQ(x.ik_cost, 0.25);
    EXPECT_DOUBLE_EQ(x.ik_d_col, 0.002);
    EXPECT_DOUBLE_EQ(x.ik_d_sta, 0.3);
    // What v1 did not have stays at the record's defaults.
    EXPECT_EQ(x.target, -1);
    EXPECT_EQ(x.path_id, 0u);
    EXPECT_EQ(x.armed, 0);
    ++n;
  }
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(r.info().clean_end) << r.info().end_detail;
  EXPECT_EQ(r.info().summary, "ticks = 3\n");
}

// A real v1 file, written by `ctrguide haptics --sim` before the format changed (cut to its first
// two record blocks and its summary), with the CSV that program's `log export` wrote from it: the
// reader must give the same values, column by column, under today's names.
TEST(LogV1, TheLastV1WritersFileReadsAsItsOwnExportSaid) {
  const std::string dir = std::string(CTR_SOURCE_DIR) + "/tests/data/logs/";
  std::ifstream csv(dir + "haptics_v1.csv");
  ASSERT_TRUE(csv) << dir;
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cols.push_back(c);
  }
  const std::map<std::string, std::string> renamed = {{"mode", "haptic_mode"}, {"ik_n_q", "n_q"}};
  const std::string today = tmp("v1_today.csv");
  ASSERT_EQ(exportCsv(dir + "haptics_v1.ctrlog", today), 200u);
  std::ifstream now(today);
  std::string now_line;
  std::getline(now, now_line);
  std::map<std::string, std::size_t> at;
  {
    std::stringstream ss(now_line);
    std::size_t k = 0;
    for (std::string c; std::getline(ss, c, ',');) at[c] = k++;
  }
  int rows = 0, compared = 0;
  while (std::getline(csv, line)) {
    ASSERT_TRUE(std::getline(now, now_line)) << "row " << rows;
    std::vector<std::string> a, b;
    std::stringstream sa(line), sb(now_line);
    for (std::string c; std::getline(sa, c, ',');) a.push_back(c);
    for (std::string c; std::getline(sb, c, ',');) b.push_back(c);
    ASSERT_EQ(a.size(), cols.size());
    for (std::size_t k = 0; k < cols.size(); ++k) {
      if (cols[k] == "ik_seq") continue;  // the one v1 field today's record has no place for
      const auto rn = renamed.find(cols[k]);
      const auto j = at.find(rn == renamed.end() ? cols[k] : rn->second);
      ASSERT_NE(j, at.end()) << cols[k];
      ASSERT_EQ(a[k], b[j->second]) << "row " << rows << " column " << cols[k];
      ++compared;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 200);
  EXPECT_EQ(compared, 200 * 51);
  LogReader r(dir + "haptics_v1.ctrlog");
  const LogInfo info = r.readAll();
  EXPECT_TRUE(info.clean_end) << info.end_detail;
  EXPECT_NE(info.summary.find("ticks = 1006"), std::string::npos) << info.summary;
}

TEST(LogV1, AV1HeaderWithTheWrongRecordSizeIsRefused) {
  const std::string p = tmp("bad_v1.ctrlog");
  writeV1ByHand(p, 1);
  {
    std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(12);
    const std::uint32_t v2_size = static_cast<std::uint32_t>(logRecordBytes());
    f.write(reinterpret_cast<const char*>(&v2_size), 4);
  }
  try {
    LogReader r(p);
    FAIL() << "a v1 header with a v2 record size was accepted";
  } catch (const std::runtime_error& e) {
    // The header CRC is checked after the sizes: the size is what is named.
    EXPECT_NE(std::string(e.what()).find("record size"), std::string::npos) << e.what();
  }
}
