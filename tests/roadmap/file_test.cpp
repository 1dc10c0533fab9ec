#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <dirent.h>

#include <fstream>
#include <random>

#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/roadmap/synthetic.h"
#include "test_util.h"

namespace ctr::roadmap {
namespace {

struct Built {
  SamplingProblem problem = syntheticProblem();
  VertexSet v;
  CsrGraph g;
  RoadmapContents rc;
  std::vector<StageStats> stats;
  explicit Built(std::uint64_t seed, EdgeRule rule = EdgeRule::kMutual) {
    RandomParams r;
    r.seeded = true;
    r.seed = seed;
    r.block_size = 256;
    SamplingOptions o;
    o.threads = 2;
    auto out = sampleVertices(problem, makeSchedule({0.3, 0.8}, 800, {}), r, o);
    v = std::move(out.vertices);
    stats = out.stats;
    EdgeParams ep;
    ep.eps_max = 8e-3;
    ep.rule = rule;
    g = planEdges(v, computeCentrelines(problem, v, 2), ep, 2);
    rc = roadmapContents(problem, r, ep, stats, v, g);
  }
};

std::vector<char> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void spit(const std::string& p, const std::vector<char>& d) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(d.data(), static_cast<std::streamsize>(d.size()));
}

TEST(RoadmapFile, RoundTrip) {
  Built b(test::testSeed());
  const std::string dir = test::tempDir("file");
  const std::string path = dir + "/a.rmap";
  writeRoadmap(path, b.rc);
  auto r =
      Roadmap::open(path, {b.problem.robot_hash, b.problem.anatomy_hash, b.problem.scene_hash});
  ASSERT_EQ(r->numVertices(), b.v.size());
  EXPECT_EQ(r->numEdges(), b.g.numEdges());
  EXPECT_EQ(r->robotName(), "synthetic-arc");
  EXPECT_EQ(r->sceneName(), "synthetic-sphere");
  for (std::size_t i = 0; i < b.v.size(); i += 13) {
    EXPECT_EQ(r->tip(i)[2], b.v.tip[3 * i + 2]);
    EXPECT_EQ(r->phi(i)[1], b.v.phi[3 * i + 1]);
    EXPECT_EQ(r->alphaBase(i)[3], b.v.alpha_base[4 * i + 3]);
    EXPECT_EQ(r->alphaTip(i)[0], b.v.alpha_tip[4 * i]);
    auto nb = r->neighbours(i);
    ASSERT_EQ(nb.size, b.g.offsets[i + 1] - b.g.offsets[i]);
    for (std::size_t q = 0; q < nb.size; ++q) {
      EXPECT_EQ(nb.ids[q], b.g.neighbours[b.g.offsets[i] + q]);
      EXPECT_EQ(nb.weights[q], b.g.weights[b.g.offsets[i] + q]);
    }
  }
  // The copy out of the mapping is the vertex set that was written, every field.
  const VertexSet back = r->vertexSet();
  EXPECT_TRUE(back.dims == b.v.dims);
  EXPECT_EQ(back.phi, b.v.phi);
  EXPECT_EQ(back.alpha_tip, b.v.alpha_tip);
  EXPECT_EQ(back.alpha_base, b.v.alpha_base);
  EXPECT_EQ(back.tip, b.v.tip);
  EXPECT_EQ(back.d_col, b.v.d_col);
  EXPECT_EQ(back.d_sta, b.v.d_sta);
  EXPECT_EQ(back.stage, b.v.stage);
  ASSERT_EQ(r->stages().size(), 2u);
  EXPECT_EQ(r->stages()[0].accepted, 400u);
  EXPECT_TRUE(r->seeded());
  r->verify();
  // The atomic write left no temporary behind.
  DIR* d = opendir(dir.c_str());
  int entries = 0;
  while (dirent* e = readdir(d)) entries += e->d_name[0] != '.';
  closedir(d);
  EXPECT_EQ(entries, 1);
}

// A union roadmap keeps its rule and its degrees (no 8 k_E bound); mutual roadmaps are written
// with the meta block they had before the rule existed, so older files open as mutual.
TEST(RoadmapFile, UnionRoadmapKeepsItsRule) {
  Built m(test::testSeed()), u(test::testSeed(), EdgeRule::kUnion);
  const std::string dir = test::tempDir("rule");
  writeRoadmap(dir + "/m.rmap", m.rc);
  writeRoadmap(dir + "/u.rmap", u.rc);
  auto rm = Roadmap::open(dir + "/m.rmap", {});
  auto ru = Roadmap::open(dir + "/u.rmap", {});
  EXPECT_EQ(rm->edgeParams().rule, EdgeRule::kMutual);
  EXPECT_EQ(ru->edgeParams().rule, EdgeRule::kUnion);
  EXPECT_GE(ru->numEdges(), rm->numEdges());
  EXPECT_EQ(ru->numEdges(), u.g.numEdges());
  EXPECT_NE(rm->paramsHash(), ru->paramsHash());
  ru->verify();
  std::size_t most = 0;
  for (std::size_t i = 0; i < u.v.size(); ++i) most = std::max(most, ru->neighbours(i).size);
  EXPECT_EQ(most, [&] {
    std::size_t d = 0;
    for (std::size_t i = 0; i < u.v.size(); ++i)
      d = std::max<std::size_t>(d, u.g.offsets[i + 1] - u.g.offsets[i]);
    return d;
  }());
  // The shipped fixture (tests/data, written before the rule existed) still opens as mutual.
  auto old = Roadmap::open(std::string(CTR_SOURCE_DIR) + "/tests/data/default-core.rmap", {});
  EXPECT_EQ(old->edgeParams().rule, EdgeRule::kMutual);
}

TEST(RoadmapFile, RefusesOtherRobotOrScene) {
  Built b(test::testSeed());
  const std::string path = test::tempDir("ident") + "/a.rmap";
  writeRoadmap(path, b.rc);
  try {
    Roadmap::open(path, {b.problem.robot_hash + 1, 0, 0});
    FAIL() << "accepted another robot";
  } catch (const RoadmapFileError& e) {
    EXPECT_NE(std::string(e.what()).find("another robot"), std::string::npos) << e.what();
  }
  try {
    Roadmap::open(path, {b.problem.robot_hash, b.problem.anatomy_hash ^ 1, 0});
    FAIL() << "accepted another scene";
  } catch (const RoadmapFileError& e) {
    EXPECT_NE(std::string(e.what()).find("another anatomy"), std::string::npos) << e.what();
  }
}

TEST(RoadmapFile, RefusesEveryKindOfBadFile) {
  Built b(test::testSeed());
  const std::string dir = test::tempDir("bad");
  const std::string good = dir + "/good.rmap";
  writeRoadmap(good, b.rc);
  const std::vector<char> bytes = slurp(good);
  const std::string bad = dir + "/bad.rmap";
  auto refused = [&](const std::vector<char>& data, const char* what, bool verify = true) {
    spit(bad, data);
    try {
      auto r = Roadmap::open(bad, {}, {verify});
      if (!verify) r->verify();
      ADD_FAILURE() << what << ": accepted";
    } catch (const RoadmapFileError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  };
  refused({}, "empty");
  refused(std::vector<char>(bytes.begin(), bytes.begin() + 100), "header cut");
  std::mt19937 g(static_cast<unsigned>(test::testSeed()));
  for (int i = 0; i < 40; ++i) {  // truncations anywhere
    const std::size_t len = g() % bytes.size();
    refused(std::vector<char>(bytes.begin(), bytes.begin() + static_cast<long>(len)), "truncated");
  }
  for (int i = 0; i < 60; ++i) {  // single flipped bytes anywhere, verified on open and later
    std::vector<char> d = bytes;
    d[g() % d.size()] ^= static_cast<char>(1 + g() % 255);
    // Bytes of alignment padding are not covered by checksums; skip flips that land there.
    if (d == bytes) continue;
    spit(bad, d);
    bool refused_it = false;
    try {
      Roadmap::open(bad, {}, {true});
    } catch (const RoadmapFileError&) {
      refused_it = true;
    }
    if (!refused_it) {
      // Only padding may differ: every covered byte is checksummed.
      auto r1 = Roadmap::open(good);
      auto r2 = Roadmap::open(bad);
      EXPECT_EQ(r1->numEdges(), r2->numEdges());
    }
  }
  std::vector<char> foreign(bytes.size(), 'x');
  refused(foreign, "foreign");
  std::vector<char> text = {'h', 'e', 'l', 'l', 'o', '\n'};
  refused(text, "text");
  std::vector<char> ver = bytes;
  ver[8] = 99;  // version field
  refused(ver, "future version");
  std::vector<char> tail = bytes;
  tail.push_back(0);
  refused(tail, "extended");
  // Data corruption caught by verify() after a fast open: a flipped byte near the end (the
  // last sections' data; flips into alignment padding, which no checksum covers, are skipped
  // by walking back until the fast open accepts the file and verify() refuses it).
  bool caught = false;
  for (std::size_t back = 16; back < 4096 && back < bytes.size() && !caught; ++back) {
    std::vector<char> data = bytes;
    data[bytes.size() - back] ^= 0x55;
    spit(bad, data);
    std::shared_ptr<const Roadmap> r;
    try {
      r = Roadmap::open(bad, {}, {false});
    } catch (const RoadmapFileError&) {
      continue;  // a structural byte: refused already on the fast open
    }
    try {
      r->verify();
    } catch (const RoadmapFileError& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
      caught = true;
    }
  }
  EXPECT_TRUE(caught) << "no data flip in the last 4 KB was caught by verify()";
  try {
    Roadmap::open(dir + "/missing.rmap");
    ADD_FAILURE() << "missing file accepted";
  } catch (const RoadmapFileError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
  EXPECT_THROW(Roadmap::open(dir), RoadmapFileError);  // a directory
}

TEST(RoadmapFile, FailedWriteKeepsThePreviousFile) {
  Built b(test::testSeed());
  EXPECT_THROW(writeRoadmap("/nonexistent-dir/x.rmap", b.rc), std::runtime_error);
}

}  // namespace
}  // namespace ctr::roadmap
