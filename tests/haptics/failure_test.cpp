// Failures that stop safely (haptics): a haptics file with a typo or a wrong type is refused
// with file, line and key; a session-log writer that fails (disk full, injected) makes the loop
// send zero force and hold the set-point, and the owner sees failed(); the device I/O thread
// and the simulated device hand their exceptions over instead of ending the process.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "../support/temp_dir.h"
#include "ctr/core/worker_error.h"
#include "ctr/haptics/config.h"
#include "ctr/haptics/device.h"
#include "ctr/haptics/log_file.h"
#include "ctr/haptics/loop.h"
#include "ctr/haptics/sim_device.h"

using namespace ctr::haptics;
using Eigen::Vector3d;

namespace {
std::string writeFile(const std::string& name, const std::string& text) {
  const std::string p = ctr::test_support::uniqueTempPath(name);
  FILE* f = std::fopen(p.c_str(), "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return p;
}

void expectRefused(const std::string& text, const std::string& key, int line,
                   const std::string& says) {
  const std::string p = writeFile("hardening_haptics.yaml", text);
  try {
    loadHapticsConfig(p);
    FAIL() << "accepted: " << text;
  } catch (const HapticsConfigError& e) {
    const std::string w = e.what();
    EXPECT_EQ(e.key(), key) << w;
    EXPECT_EQ(e.line(), line) << w;
    EXPECT_NE(w.find(p + ":" + std::to_string(line)), std::string::npos) << w;
    EXPECT_NE(w.find(says), std::string::npos) << w;
    EXPECT_EQ(w.find('\n'), std::string::npos) << w;
  }
}

/// Waits (bounded, generously) until pred() holds; the test asserts the state, never the time.
template <class P>
bool eventually(P pred) {
  for (int i = 0; i < 2000; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

class FakeDevice final : public HapticDevice {
 public:
  const char* kind() const override { return "fake"; }
  bool open() override { return true; }
  bool hello(double) override { return true; }
  bool arm(const ArmRequest&, double) override { return true; }
  bool readState(DeviceState& s) override {
    ++n_;
    s.p_D = Vector3d(0.019 + 1e-6 * static_cast<double>(n_ % 500), 0, 0.05);
    s.count = n_;
    return true;
  }
  void sendForce(const Vector3d& f) override { last = f; }
  bool armed() const override { return true; }
  DeviceFault currentFault() const override { return DeviceFault::kNone; }
  void disarm() override {}
  DeviceStatus status() const override { return {}; }
  void close() override {}
  Vector3d last = Vector3d::Zero();

 private:
  std::uint64_t n_ = 0;
};

struct LoopRig {
  FakeDevice dev;
  std::unique_ptr<HapticTick> tick;
  std::unique_ptr<HapticChannels> channels = std::make_unique<HapticChannels>();
  std::unique_ptr<HapticLoop> loop;
  explicit LoopRig(const std::string& log) {
    TickConfig cfg;
    cfg.arm_ramp_s = 0;
    cfg.mapping.scale = 1.0;
    // The hand sits 1 mm from the wall of this cavity: the forbidden-region force is on.
    tick = std::make_unique<HapticTick>(cfg,
                                        std::make_shared<SphereCavity>(Vector3d(0, 0, 0.05), 0.02));
    LoopConfig lc;
    lc.use_realtime = false;
    loop = std::make_unique<HapticLoop>(dev, *tick, *channels, lc, log, "failure test\n");
  }
};
}  // namespace

TEST(HapticsConfigHardening, UnknownKeysAreRefusedWithFileLineAndKey) {
  expectRefused("device:\n  host_force_limt_N: 2\n", "device.host_force_limt_N", 2, "unknown key");
  expectRefused("gvf:\n  f_C_N: 0.6\n  range: {full_mm: 1, max: 3}\n", "gvf.range.max", 3,
                "unknown key");
  expectRefused("mapping:\n  scale: 0.5\nloops:\n  rate_hz: 500\n", "loops", 3, "unknown key");
}

TEST(HapticsConfigHardening, WrongTypesAreRefusedWithFileLineAndKey) {
  expectRefused("loop:\n  sched_fifo: maybe\n", "loop.sched_fifo", 2, "true or false");
  expectRefused("loop:\n  rate_hz: [1000]\n", "loop.rate_hz", 2, "expected a number");
  expectRefused("mapping:\n  offset_mm: [0, x, 0]\n", "mapping.offset_mm[1]", 2,
                "expected a number");
  expectRefused("device:\n  host_force_limit_N: 300\n", "device.host_force_limit_N", 2,
                "expected a number in");
  expectRefused("- just\n- a list\n", "", 1, "expected a map");
  expectRefused("device: {watchdog_ms: 20\n", "", 2, "not valid YAML");
}

TEST(HapticsConfigHardening, TheDefaultFileIsAccepted) {
  EXPECT_NO_THROW(loadHapticsConfig(std::string(CTR_SOURCE_DIR) + "/config/haptics/default.yaml"));
}

// An injected failure in the log-writer thread: the loop turns forces off and holds its
// set-point from the next tick on; the owner sees failed() and the reason; stop() does not
// throw. Ticks run on a simulated clock (tickOnce), the writer on its own thread.
TEST(LoopFailure, LogWriterFailureForcesOffAndHolds) {
  const std::string log = ctr::test_support::uniqueTempPath("loop_failure.ctrlog");
  LoopRig rig(log);
  ctr::core::armFailPoint("haptics.log_writer");
  int t = 0;
  const bool failed = eventually([&] {
    rig.loop->tickOnce(1e-3 * t++, 0);
    return rig.loop->failed();
  });
  ctr::core::armFailPoint("haptics.log_writer", false);
  ASSERT_TRUE(failed);
  EXPECT_NE(rig.loop->failure().find("injected failure: haptics.log_writer"), std::string::npos)
      << rig.loop->failure();
  rig.loop->tickOnce(1e-3 * t++, 0);
  const Vector3d held = rig.loop->lastOutput().p_W;
  for (int i = 0; i < 100; ++i) {
    rig.loop->tickOnce(1e-3 * t++, 0);
    EXPECT_EQ(rig.dev.last, Vector3d::Zero());
    EXPECT_EQ(rig.loop->lastOutput().p_W, held);
    EXPECT_TRUE(rig.loop->lastOutput().mode & kModeFault);
  }
  EXPECT_NO_THROW(rig.loop->stop());
}

namespace {
constexpr rlim_t kDiskLimit = 64 * 1024;

// Whether this file system refuses a write past RLIMIT_FSIZE (a FUSE or sandbox file system may
// not): the disk-full test's premise, probed in the calling process with the soft limit lowered
// for the probe and restored after it.
bool fileSizeLimitEnforced(const std::string& dir_file) {
  rlimit old{};
  if (getrlimit(RLIMIT_FSIZE, &old) != 0) return false;
  if (old.rlim_max != RLIM_INFINITY && old.rlim_max < kDiskLimit) return false;
  struct sigaction ign {
  }, prev{};
  ign.sa_handler = SIG_IGN;
  sigaction(SIGXFSZ, &ign, &prev);
  rlimit low = old;
  low.rlim_cur = kDiskLimit;
  bool refused = false;
  if (setrlimit(RLIMIT_FSIZE, &low) == 0) {
    const int fd = ::open(dir_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) {
      static char zeros[4096];
      for (rlim_t done = 0; done <= kDiskLimit && !refused; done += sizeof zeros)
        refused = ::write(fd, zeros, sizeof zeros) < 0 && errno == EFBIG;
      ::close(fd);
    }
    setrlimit(RLIMIT_FSIZE, &old);
  }
  ::unlink(dir_file.c_str());
  sigaction(SIGXFSZ, &prev, nullptr);
  return refused;
}

// The disk-full session, in its own process (it ends with _exit): the loop under RLIMIT_FSIZE
// until its log writer fails, then forces off. Exit 0 when all held; the other codes say what
// did not, with a line on stderr.
[[noreturn]] void diskFullChild(const std::string& log) {
  signal(SIGXFSZ, SIG_IGN);
  rlimit rl{kDiskLimit, kDiskLimit};
  if (setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(10);
  LoopRig rig(log);
  int t = 0;
  // The writer thread finds the full disk when it next drains the queue. Tick in batches of
  // 50 and give it the processor between batches until it has failed, bounded at 60 s of wall
  // time. The test asserts the state and never the time.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool failed = false;
  while (!failed && std::chrono::steady_clock::now() < give_up) {
    for (int i = 0; i < 50 && !failed; ++i) {
      rig.loop->tickOnce(1e-3 * t++, 0);
      failed = rig.loop->failed();
    }
    if (!failed) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!failed) {
    struct stat st {};
    const long size = ::stat(log.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
    std::fprintf(stderr, "child: no failure after %d ticks; log %ld bytes (limit %ld)\n", t, size,
                 static_cast<long>(kDiskLimit));
    _exit(11);
  }
  if (rig.loop->failure().find(log) == std::string::npos) _exit(12);
  for (int i = 0; i < 10; ++i) {
    rig.loop->tickOnce(1e-3 * t++, 0);
    if (rig.dev.last != Vector3d::Zero()) _exit(13);
  }
  rig.loop->stop();
  _exit(0);
}
}  // namespace

// Disk full during a session: a child process runs the loop under RLIMIT_FSIZE (SIGXFSZ
// ignored: write() fails with EFBIG as a full disk fails with ENOSPC). Forces go off, the
// set-point holds, and the log reads back clean up to its last complete block.
//
// The child is a fresh process (gtest's "threadsafe" death-test style re-executes this binary),
// not a fork that goes on running: this process has threads of its own before the test starts
// (a library's thread pool, started when it is loaded), and a fork's child inherits the locks
// they held at that moment without the threads that would release them. In CI's ASan stage the
// child's log-writer thread hung in the allocator's lock at its start (gdb, 2026-12-25): the
// loop then ticked for 60 s and the log stayed a bare header.
TEST(LoopFailure, DiskFullEndsTheSessionWithAValidLog) {
  const std::string log =
      ctr::test_support::pathSharedWithChild("CTR_TEST_DISK_FULL_LOG", "loop_disk_full.ctrlog");
  ::unlink(log.c_str());
  if (!fileSizeLimitEnforced(log + ".probe")) {
    GTEST_SKIP() << "the file system of " << log << " does not enforce RLIMIT_FSIZE";
  }
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(diskFullChild(log), ::testing::ExitedWithCode(0), "");
  unsetenv("CTR_TEST_DISK_FULL_LOG");
  LogReader r(log);
  const LogInfo info = r.readAll();
  EXPECT_TRUE(info.clean_end) << info.end_detail;
  EXPECT_GT(info.records, 0u);
  EXPECT_EQ(info.records % 100, 0u);  // whole blocks only
  ::unlink(log.c_str());
}

TEST(DeviceFailure, SimulatedDeviceThreadHandsItsErrorOver) {
  SimDeviceOptions o;
  o.trace_capacity = 0;
  SimulatedDevice sim(o);
  ctr::core::armFailPoint("haptics.sim_device");
  sim.start();
  const bool failed = eventually([&] { return !sim.stats().error.empty(); });
  ctr::core::armFailPoint("haptics.sim_device", false);
  ASSERT_TRUE(failed);
  EXPECT_NE(sim.stats().error.find("injected failure"), std::string::npos);
  EXPECT_EQ(sim.stats().force_D, Eigen::Vector3d::Zero());
  sim.stop();
}

TEST(DeviceFailure, SerialIoThreadFailureLatchesHostFailure) {
  SimDeviceOptions o;
  o.trace_capacity = 0;
  SimulatedDevice sim(o);
  sim.start();
  SerialOptions so;
  so.port = sim.portName();
  so.state_timeout_s = 0.05;
  auto dev = makeSerialDevice(so);
  ASSERT_TRUE(dev->open()) << dev->status().fault_detail;
  ASSERT_TRUE(dev->hello(3.0)) << dev->status().fault_detail;
  ctr::core::armFailPoint("haptics.device_io");
  const bool failed = eventually([&] { return dev->currentFault() == DeviceFault::kHostFailure; });
  ctr::core::armFailPoint("haptics.device_io", false);
  ASSERT_TRUE(failed);
  EXPECT_FALSE(dev->armed());
  EXPECT_NE(dev->status().fault_detail.find("device I/O thread failed"), std::string::npos)
      << dev->status().fault_detail;
  dev->close();
  sim.stop();
}
