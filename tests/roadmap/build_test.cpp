#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <thread>

#include "ctr/roadmap/build.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

BuildRequest request(const std::string& out, std::uint64_t seed, std::uint64_t n) {
  BuildRequest q;
  q.out_path = out;
  q.stages = makeSchedule({0.3, 0.6, 0.9}, n, {});
  q.random.seeded = true;
  q.random.seed = seed;
  q.random.block_size = 128;
  q.edges.eps_max = 8e-3;
  q.threads = 2;
  q.sync_interval_s = 0.05;
  return q;
}

long fileSize(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
}

/// `problem` with hooks called before each evaluation and each centre line (from the worker
/// threads), e.g. to raise a stop token at a chosen moment.
SamplingProblem hooked(const SamplingProblem& problem, std::function<void()> on_evaluate,
                       std::function<void()> on_centreline) {
  struct Hooked : SampleEvaluator {
    std::unique_ptr<SampleEvaluator> inner;
    std::function<void()> on_evaluate, on_centreline;
    bool evaluate(const double* phi, const double* a, const AcceptThresholds& t,
                  VertexRecord& out) override {
      if (on_evaluate) on_evaluate();
      return inner->evaluate(phi, a, t, out);
    }
    void centreline(const double* phi, const double* a, double step,
                    std::vector<Eigen::Vector3d>& out) override {
      if (on_centreline) on_centreline();
      inner->centreline(phi, a, step, out);
    }
  };
  SamplingProblem p = problem;
  p.make_evaluator = [problem, on_evaluate, on_centreline]() -> std::unique_ptr<SampleEvaluator> {
    auto e = std::make_unique<Hooked>();
    e->inner = problem.make_evaluator();
    e->on_evaluate = on_evaluate;
    e->on_centreline = on_centreline;
    return e;
  };
  return p;
}

TEST(Build, BuildsOnceThenRecognisesTheFile) {
  const auto problem = syntheticProblem();
  const std::string out = test::tempDir("build") + "/r.rmap";
  auto q = request(out, test::testSeed(), 1500);
  const BuildReport a = buildRoadmap(problem, q);
  ASSERT_TRUE(a.complete);
  EXPECT_FALSE(a.already_done);
  EXPECT_EQ(a.vertices, 1500u);
  EXPECT_EQ(fileSize(journalPath(out)), -1) << "journal removed after success";
  auto r = Roadmap::open(out, {problem.robot_hash, problem.anatomy_hash, problem.scene_hash});
  EXPECT_EQ(r->numVertices(), 1500u);
  const BuildReport b = buildRoadmap(problem, q);
  EXPECT_TRUE(b.already_done);
}

TEST(Build, StoppedBuildResumesToTheSameRoadmap) {
  const auto problem = syntheticProblem();
  const std::string dir = test::tempDir("resume");
  const auto seed = test::testSeed();
  // Reference, uninterrupted.
  ASSERT_TRUE(buildRoadmap(problem, request(dir + "/ref.rmap", seed, 1500)).complete);
  // Interrupted (stop flag raised by the evaluator after 1500 samples), then resumed.
  std::atomic<bool> stop{false};
  auto q = request(dir + "/r.rmap", seed, 1500);
  q.stop = &stop;
  std::atomic<int> counted{0};
  const auto slow_problem = hooked(
      problem,
      [&] {
        if (++counted > 1500) stop = true;
      },
      nullptr);
  const BuildReport first = buildRoadmap(slow_problem, q);
  ASSERT_FALSE(first.complete);
  ASSERT_GT(fileSize(journalPath(q.out_path)), 0);
  // A torn tail (half a chunk) must be tolerated.
  {
    std::ofstream j(journalPath(q.out_path), std::ios::binary | std::ios::app);
    j.write("\x01\x00\x00\x00\xff\x00\x00\x00garbage", 15);
  }
  q.stop = nullptr;
  q.progress = nullptr;
  const BuildReport second = buildRoadmap(problem, q);
  ASSERT_TRUE(second.complete);
  EXPECT_GT(second.blocks_resumed, 0u);
  auto a = Roadmap::open(dir + "/ref.rmap"), b = Roadmap::open(q.out_path);
  ASSERT_EQ(a->numVertices(), b->numVertices());
  for (std::size_t i = 0; i < a->numVertices(); ++i) {
    ASSERT_EQ(a->phi(i), b->phi(i)) << i;
    ASSERT_EQ(a->alphaTip(i), b->alphaTip(i)) << i;
  }
  EXPECT_EQ(a->numEdges(), b->numEdges());
}

TEST(Build, StopAfterSamplingKeepsTheJournalAndResumes) {
  // The stop token raised by the first centre line (sampling done, local planning not): the
  // build stops without writing OUT and keeps the complete journal; a re-run finishes it.
  const auto problem = syntheticProblem();
  const std::string dir = test::tempDir("stop-finish");
  const auto seed = test::testSeed();
  ASSERT_TRUE(buildRoadmap(problem, request(dir + "/ref.rmap", seed, 1500)).complete);
  std::atomic<bool> stop{false};
  const auto stopping = hooked(problem, nullptr, [&] { stop = true; });
  auto q = request(dir + "/r.rmap", seed, 1500);
  q.stop = &stop;
  const BuildReport first = buildRoadmap(stopping, q);
  EXPECT_FALSE(first.complete);
  EXPECT_TRUE(stop.load());
  EXPECT_EQ(fileSize(q.out_path), -1) << "nothing written when stopped";
  ASSERT_GT(fileSize(journalPath(q.out_path)), 0);
  ASSERT_EQ(first.stats.size(), 3u);
  for (const StageStats& st : first.stats) EXPECT_GE(st.accepted, st.target) << "sampling done";
  q.stop = nullptr;
  const BuildReport second = buildRoadmap(problem, q);
  ASSERT_TRUE(second.complete);
  EXPECT_GT(second.blocks_resumed, 0u);
  auto a = Roadmap::open(dir + "/ref.rmap"), b = Roadmap::open(q.out_path);
  ASSERT_EQ(a->numVertices(), b->numVertices());
  EXPECT_EQ(a->numEdges(), b->numEdges());
}

TEST(Build, JournalOfOtherParametersIsRefused) {
  const auto problem = syntheticProblem();
  const std::string dir = test::tempDir("mismatch");
  std::atomic<bool> stop{true};
  auto q = request(dir + "/r.rmap", 1, 1500);
  q.stop = &stop;
  EXPECT_FALSE(buildRoadmap(problem, q).complete);
  auto q2 = request(dir + "/r.rmap", 2, 1500);
  try {
    buildRoadmap(problem, q2);
    FAIL() << "journal of another seed accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("seed 2 vs 1"), std::string::npos) << e.what();
  }
}

TEST(Build, KilledChildProcessResumesToAValidFile) {
#if defined(__SANITIZE_THREAD__)
  // The child forks from a process that has run threads and starts its own: ThreadSanitizer
  // does not support that (the child dies at once). Runs in the release and ASan suites.
  GTEST_SKIP() << "fork of a multi-threaded process is not supported under ThreadSanitizer";
#endif
  const std::string dir = test::tempDir("kill");
  const std::string out = dir + "/k.rmap";
  const auto seed = test::testSeed();
  SyntheticOptions slow;
  slow.eval_cost_us = 20;  // ~ a real evaluator: the build takes a few seconds
  const auto problem = syntheticProblem(slow);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    buildRoadmap(problem, request(out, seed, 3000));
    _exit(0);
  }
  // Wait until some blocks are in the journal, then SIGKILL.
  const auto t0 = std::chrono::steady_clock::now();
  while (fileSize(journalPath(out)) < 20000 &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child finished before it was killed";
  ASSERT_EQ(fileSize(out), -1);
  const BuildReport rep = buildRoadmap(syntheticProblem(), request(out, seed, 3000));
  ASSERT_TRUE(rep.complete);
  EXPECT_GT(rep.blocks_resumed, 0u);
  auto r = Roadmap::open(out, {problem.robot_hash, problem.anatomy_hash, problem.scene_hash});
  EXPECT_EQ(r->numVertices(), 3000u);
  r->verify();
}

}  // namespace
}  // namespace ctr::roadmap
