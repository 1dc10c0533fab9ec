// Writes the seed corpora of the fuzz harnesses from the project's own writers (run by hand,
// outputs committed under tests/fuzz/corpus/): fuzz_make_corpus tests/fuzz/corpus
// Each file is small (a few KB); the first byte of binary seeds is the harness's mode byte.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../anatomy/mat_writer.h"
#include "ctr/anatomy/anatomy.h"
#include "ctr/haptics/log_file.h"
#include "ctr/haptics/protocol.h"
#include "ctr/roadmap/builder.h"
#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/roadmap.h"
#include "ctr/roadmap/synthetic.h"
#include "ctr/session/session_log.h"

using namespace ctr;

namespace {
std::vector<std::uint8_t> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void save(const std::string& p, std::uint8_t mode, const std::vector<std::uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.put(static_cast<char>(mode));
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  std::printf("%s: %zu bytes\n", p.c_str(), b.size() + 1);
}
void saveText(const std::string& p, std::uint8_t mode, const std::string& t) {
  save(p, mode, std::vector<std::uint8_t>(t.begin(), t.end()));
}
void frame(std::vector<std::uint8_t>& out, haptics::wire::Frame& f, std::uint16_t seq) {
  f.seq = seq;
  std::uint8_t buf[haptics::wire::kMaxEncoded];
  const std::size_t n = haptics::wire::encodeFrame(f, buf, sizeof buf);
  out.insert(out.end(), buf, buf + n);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_corpus CORPUS_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  const std::string tmp = "/tmp/ctr_make_corpus";
  // Meshes: a 40 mm cube in each format (mode byte: 0 stl, 1 obj, 2 ply).
  anatomy::TriangleMesh m;
  const double h = 0.02;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  const int tri[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : tri) m.triangles.emplace_back(t[0], t[1], t[2]);
  anatomy::writeStl(m, tmp + ".stl");
  save(dir + "/mesh/cube_binary.stl", 0, slurp(tmp + ".stl"));
  std::string ascii = "solid cube\n", obj, ply;
  for (const auto& v : m.vertices) {
    obj += "v " + std::to_string(v.x() * 1e3) + " " + std::to_string(v.y() * 1e3) + " " +
           std::to_string(v.z() * 1e3) + "\n";
  }
  ply =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : m.vertices) {
    ply += std::to_string(v.x() * 1e3) + " " + std::to_string(v.y() * 1e3) + " " +
           std::to_string(v.z() * 1e3) + "\n";
  }
  for (const auto& t : m.triangles) {
    ascii += "facet normal 0 0 0\n outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[static_cast<std::size_t>(t[k])];
      ascii += "  vertex " + std::to_string(v.x() * 1e3) + " " + std::to_string(v.y() * 1e3) + " " +
               std::to_string(v.z() * 1e3) + "\n";
    }
    ascii += " endloop\nendfacet\n";
    obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
           std::to_string(t[2] + 1) + "\n";
    ply += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
           "\n";
  }
  ascii += "endsolid cube\n";
  saveText(dir + "/mesh/cube_ascii.stl", 0, ascii);
  saveText(dir + "/mesh/cube.obj", 1, obj);
  saveText(dir + "/mesh/cube.ply", 2, ply);
  // The same cube as MAT files (mode 3: variable FV; mode 7: no name), written by matio: v5
  // (int32 faces), compressed v5 beside a second variable (v7.3 is not fuzzed: mesh_fuzz.cpp).
  {
    anatomy::TriangleMesh mm = m;
    for (auto& v : mm.vertices) v *= 1e3;
    anatomy::test::writeMat(tmp + ".mat", {anatomy::test::faceVertex("FV", mm, MAT_C_INT32)});
    save(dir + "/mesh/cube_v5.mat", 3, slurp(tmp + ".mat"));
    anatomy::test::writeMat(
        tmp + ".mat",
        {anatomy::test::matMatrix("Binary", std::vector<double>(6, 1.0), 2, 3, MAT_C_UINT8),
         anatomy::test::faceVertex("FV", mm)},
        MAT_FT_MAT5, MAT_COMPRESSION_ZLIB);
    save(dir + "/mesh/cube_v5_compressed.mat", 7, slurp(tmp + ".mat"));
  }

  // Logs (version 2): 25 records in a block and a summary (mode 1: CRCs fixed by the harness).
  // The v1 seeds small_v1*.ctrlog were written by the v1 writer (until 2026-12-25) and stay.
  {
    haptics::LogWriter w(tmp + ".ctrlog", "format = ctrguide haptics log 2\n", 100);
    for (int i = 0; i < 25; ++i) {
      haptics::LogRecord r;
      r.tick = static_cast<std::uint64_t>(i);
      r.t_s = i * 1e-3;
      r.n_q = 7;
      w.append(r);
    }
    w.flush();
    w.writeSummary("ticks = 25\n");
  }
  save(dir + "/session_log/small.ctrlog", 1, slurp(tmp + ".ctrlog"));
  save(dir + "/session_log/small_strict.ctrlog", 0, slurp(tmp + ".ctrlog"));
  // A session log with events (a plan with its path, an action) between record blocks.
  {
    session::SessionLogWriter w(tmp + ".ctrlog", "format = ctrguide session log 2\nseed = 1\n", 0.0,
                                10);
    for (int i = 0; i < 12; ++i) {
      if (i == 3) {
        session::Event e;
        e.tick = 3;
        e.kind = session::EventKind::kPlan;
        e.text = "found";
        e.path = {{0.0, 0.0, 0.01}, {0.001, 0.0, 0.02}};
        w.event(e);
        e.kind = session::EventKind::kAction;
        e.action = session::Action::kRequestPlan;
        e.source = session::ActionSource::kKey;
        e.path.clear();
        w.event(e);
      }
      session::SessionRecord r;
      r.tick = static_cast<std::uint64_t>(i);
      r.t_s = i * 1e-3;
      r.target = 0;
      w.append(r);
    }
    w.writeSummary("ticks = 12\n");
  }
  save(dir + "/session_log/session_events.ctrlog", 1, slurp(tmp + ".ctrlog"));

  // Roadmap: a tiny one on the synthetic scene (mode 1: checksums fixed by the harness).
  const roadmap::SamplingProblem problem = roadmap::syntheticProblem();
  roadmap::RandomParams r;
  r.seeded = true;
  r.seed = 11;
  r.block_size = 64;
  roadmap::SamplingOptions so;
  so.threads = 1;
  auto out = roadmap::sampleVertices(problem, roadmap::makeSchedule({0.5}, 24, {}), r, so);
  roadmap::EdgeParams ep;
  ep.eps_max = 8e-3;
  const roadmap::CsrGraph g = roadmap::planEdges(
      out.vertices, roadmap::computeCentrelines(problem, out.vertices, 1), ep, 1);
  roadmap::writeRoadmap(tmp + ".ctrmap",
                        roadmap::roadmapContents(problem, r, ep, out.stats, out.vertices, g));
  save(dir + "/roadmap/tiny.ctrmap", 1, slurp(tmp + ".ctrmap"));
  save(dir + "/roadmap/tiny_strict.ctrmap", 0, slurp(tmp + ".ctrmap"));

  // Journal chunk stream (mode 1: after the harness's own header): two blocks and a wall chunk.
  {
    roadmap::BlockResult b;
    b.stage = 0;
    b.block = 0;
    b.evaluated = 64;
    for (std::size_t i = 0; i < 2 && i < out.vertices.size(); ++i) {
      roadmap::VertexRecord v;
      b.index.push_back(static_cast<std::uint32_t>(i));
      b.vertices.push_back(v);
    }
    std::vector<std::uint8_t> s;
    auto chunk = [&](std::uint32_t kind, const std::vector<unsigned char>& p) {
      const std::uint32_t n = static_cast<std::uint32_t>(p.size());
      const std::uint64_t sum = 0;  // the harness rewrites it
      s.insert(s.end(), reinterpret_cast<const std::uint8_t*>(&kind),
               reinterpret_cast<const std::uint8_t*>(&kind) + 4);
      s.insert(s.end(), reinterpret_cast<const std::uint8_t*>(&n),
               reinterpret_cast<const std::uint8_t*>(&n) + 4);
      s.insert(s.end(), reinterpret_cast<const std::uint8_t*>(&sum),
               reinterpret_cast<const std::uint8_t*>(&sum) + 8);
      s.insert(s.end(), p.begin(), p.end());
    };
    chunk(1, roadmap::encodeBlock(b, problem.dims));
    b.block = 1;
    chunk(1, roadmap::encodeBlock(b, problem.dims));
    std::vector<unsigned char> wall(12, 0);
    chunk(2, wall);
    save(dir + "/journal/two_blocks.bin", 1, s);
  }

  // Wire: a device's STATE stream, and a host's HELLO, ARM, FORCE, DISARM session.
  {
    using namespace haptics::wire;
    std::vector<std::uint8_t> dev, host;
    for (std::uint16_t i = 0; i < 4; ++i) {
      State st{};
      Frame f;
      pack(st, f);
      frame(dev, f, i);
    }
    Frame f;
    Hello hello{};
    pack(hello, f);
    frame(host, f, 0);
    Arm arm{};
    arm.watchdog_ms = 20;
    arm.force_limit_mN = 3000;
    pack(arm, f);
    frame(host, f, 1);
    for (std::uint16_t i = 2; i < 6; ++i) {
      Force fo{};
      fo.force_mN[0] = 500;
      pack(fo, f);
      frame(host, f, i);
    }
    packEmpty(MsgType::kDisarm, f);
    frame(host, f, 6);
    save(dir + "/wire/states", 0, dev);
    save(dir + "/wire/host_session", 0, host);
    std::vector<std::uint8_t> body(host.begin(), host.end());
    body.insert(body.begin(), 0);  // a leading delimiter
    std::ofstream(dir + "/device_command/host_session", std::ios::binary)
        .write(reinterpret_cast<const char*>(body.data()),
               static_cast<std::streamsize>(body.size()));
  }
  return 0;
}
