// Session log hardening: crafted sizes never read or allocate past the file, and a disk that
// fills (here: a file-size limit in a child process) leaves a log valid up to its last block.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "../support/temp_dir.h"
#include "ctr/haptics/crc32c.h"
#include "ctr/haptics/log_file.h"

using namespace ctr::haptics;

namespace {
std::string tmp(const std::string& name) { return ctr::test_support::uniqueTempPath(name); }

template <class T>
void put(std::vector<std::uint8_t>& b, T v) {
  const auto at = b.size();
  b.resize(at + sizeof(T));
  std::memcpy(b.data() + at, &v, sizeof(T));
}

/// A valid header with `text_len` claimed (the text itself: `text`).
std::vector<std::uint8_t> header(std::uint32_t text_len, const std::string& text) {
  std::vector<std::uint8_t> b(8);
  std::memcpy(b.data(), "CTRHLOG1", 8);
  put(b, kLogVersion);
  put(b, static_cast<std::uint32_t>(logRecordBytes()));
  put(b, 0.0);
  put(b, text_len);
  b.insert(b.end(), text.begin(), text.end());
  put(b, crc32c(b.data(), b.size()));
  return b;
}

void block(std::vector<std::uint8_t>& b, std::uint16_t type, std::uint32_t count,
           std::uint32_t bytes, std::uint32_t payload) {
  const auto at = b.size();
  put(b, std::uint32_t{0x314B4C42});
  put(b, type);
  put(b, std::uint16_t{0});
  put(b, std::uint32_t{0});
  put(b, count);
  put(b, bytes);
  b.resize(b.size() + payload, 0x41);
  put(b, crc32c(b.data() + at, b.size() - at));
}

void save(const std::string& p, const std::vector<std::uint8_t>& b) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}
}  // namespace

// The crafted log of the hardening issue (about 150 bytes): count * record_bytes wraps around
// 32 bits to the small payload; `ctrguide log info` died of SIGSEGV reading the records.
TEST(SessionLogHardening, CountTimesRecordSizeWrapping32BitsIsNotRecords) {
  const std::uint64_t rb = logRecordBytes();
  const std::uint64_t count = ((1ull << 32) + rb - 1) / rb;  // count * rb just above 2^32
  const auto bytes = static_cast<std::uint32_t>(count * rb - (1ull << 32));
  ASSERT_LT(bytes, rb);
  auto b = header(0, "");
  block(b, 1, static_cast<std::uint32_t>(count), bytes, bytes);
  const std::string p = tmp("wrap.ctrlog");
  save(p, b);
  LogReader r(p);
  const LogInfo info = r.readAll();
  EXPECT_EQ(info.records, 0u);
  EXPECT_FALSE(info.clean_end) << "a block that is not its records is damage";
  EXPECT_NE(info.end_detail.find("damaged block 0"), std::string::npos) << info.end_detail;
}

// Issue 23's file: good records, then a last block (CRC correct) claiming 536,870,912 records
// in 0 bytes. Before, the reader skipped it and called the end clean; it is damage, and the
// records before it are kept.
TEST(SessionLogHardening, ALastBlockClaimingRecordsInZeroBytesIsDamage) {
  const std::string p = tmp("claims.ctrlog");
  {
    LogWriter w(p, "h", 10);
    for (int i = 0; i < 25; ++i) {
      LogRecord r;
      r.tick = static_cast<std::uint64_t>(i);
      r.t_s = 1e-3 * i;
      w.append(r);
    }
  }  // 3 record blocks (10, 10, 5) and the summary
  std::ifstream in(p, std::ios::binary);
  std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)), {});
  block(b, 1, 536870912u, 0, 0);
  save(p, b);
  LogReader r(p);
  const LogInfo info = r.readAll();
  EXPECT_EQ(info.records, 25u);
  EXPECT_FALSE(info.clean_end);
  EXPECT_NE(info.end_detail.find("claims 536870912 records"), std::string::npos) << info.end_detail;
}

TEST(SessionLogHardening, SizesBeyondTheFileAreRefusedBeforeAllocation) {
  // Header text claims 1 MiB in a 40-byte file.
  const std::string p = tmp("bigtext.ctrlog");
  save(p, header(1u << 20, "abcd"));
  EXPECT_THROW(LogReader r(p), std::runtime_error);
  // A block claims 60 MiB of payload; the file holds 24 bytes of it.
  auto b = header(0, "");
  block(b, 1, 1, 60u << 20, 0);
  const std::string q = tmp("bigblock.ctrlog");
  save(q, b);
  LogReader r(q);
  const LogInfo info = r.readAll();
  EXPECT_EQ(info.records, 0u);
  EXPECT_FALSE(info.clean_end);
  EXPECT_NE(info.end_detail.find("truncated"), std::string::npos) << info.end_detail;
}

// The disk-full writer, in its own process (it ends with _exit): exit 0 when the writer threw
// naming the file.
[[noreturn]] static void fullDiskChild(const std::string& p, rlim_t limit) {
  signal(SIGXFSZ, SIG_IGN);
  rlimit rl{limit, limit};
  if (setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(10);
  try {
    LogWriter w(p, std::string(4000, 'h'), 10);
    for (int i = 0; i < 1000; ++i) {
      LogRecord r;
      r.tick = static_cast<std::uint64_t>(i);
      w.append(r);
    }
    _exit(11);  // never ran out of room
  } catch (const std::runtime_error& e) {
    const bool named = std::strstr(e.what(), p.c_str()) != nullptr;
    _exit(named ? 0 : 12);
  }
}

// Disk full: a child process writes under RLIMIT_FSIZE (SIGXFSZ ignored, so write() fails with
// EFBIG, as on a full disk it fails with ENOSPC). The writer throws naming the file, cuts the
// torn block, and the log reads back cleanly up to its last complete block. The child is a
// fresh process (gtest's "threadsafe" death tests), not a fork of this one, which has a
// library's threads: a fork's child can inherit the allocator's lock held by one of them
// (failure_test.cpp, LoopFailure.DiskFullEndsTheSessionWithAValidLog, says how it was found).
TEST(SessionLogHardening, FileSizeLimitLeavesAValidLogUpToItsLastBlock) {
  const std::string p = ctr::test_support::pathSharedWithChild("CTR_TEST_FULL_LOG", "full.ctrlog");
  ::unlink(p.c_str());
  const std::size_t block_bytes = 20 + 10 * logRecordBytes() + 4;
  const rlim_t limit = 4096 + 3 * block_bytes + block_bytes / 2;  // room for 3.5 blocks
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(fullDiskChild(p, limit), ::testing::ExitedWithCode(0), "");
  unsetenv("CTR_TEST_FULL_LOG");
  LogReader r(p);
  const LogInfo info = r.readAll();
  EXPECT_TRUE(info.clean_end) << info.end_detail;
  EXPECT_EQ(info.records, 30u);  // three complete blocks of ten
  EXPECT_EQ(info.blocks, 3u);
}

#include <dirent.h>

namespace ctr::haptics {
namespace {

int openDescriptors() {
  int n = 0;
  if (DIR* d = ::opendir("/proc/self/fd")) {
    while (::readdir(d)) ++n;
    ::closedir(d);
  }
  return n;
}

TEST(SessionLogHardening, RefusedFilesLeaveNoDescriptorOpen) {
  // Found by the session_log fuzzer: the reader's constructor threw after fopen, so no
  // destructor closed the file; after ~30,000 refused inputs fopen itself failed (EMFILE).
  char tmpl[] = "/tmp/ctr_log_fd_XXXXXX";
  const int fd = ::mkstemp(tmpl);
  ASSERT_GE(fd, 0);
  const char junk[64] = "CTRHLOG\0 not a real header, long enough to be read";
  ASSERT_EQ(::write(fd, junk, sizeof junk), static_cast<ssize_t>(sizeof junk));
  ::close(fd);
  const int before = openDescriptors();
  for (int i = 0; i < 200; ++i) {
    EXPECT_THROW(LogReader r(tmpl), std::runtime_error);
  }
  EXPECT_EQ(openDescriptors(), before);
  ::unlink(tmpl);
}

}  // namespace
}  // namespace ctr::haptics
