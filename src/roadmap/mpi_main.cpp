// ctrguide-mpi: the roadmap build across MPI ranks (SPEC 3 "Distributed").
//   rank 0, the coordinator: reads the journal (resume), sends the configuration (scene,
//     identity hashes, random parameters, schedule) to the workers, hands out blocks one at a
//     time with the gamma_phi and thresholds that apply to them (so it changes them from stage
//     to stage, or through --control, while workers run), journals each returned batch
//     (block) before anything else, assembles, and writes the file;
//   ranks 1..N-1, the workers: evaluate blocks and return the accepted vertices in batches.
// Local planning runs on the coordinator's threads, or across all ranks for large roadmaps
// (each rank selects the octant neighbours of a slice of the vertices).
// Usage: mpirun -np N ctrguide-mpi --scene FILE --out FILE.rmap [same options as
// `ctrguide roadmap build`].
#include <mpi.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "ctr/core/clock.h"
#include "ctr/core/stop.h"
#include "ctr/core/threads.h"
#include "ctr/core/units.h"
#include "ctr/roadmap/command.h"
#include "ctr/roadmap/terminal.h"

namespace {

using namespace ctr::roadmap;
using Clock = std::chrono::steady_clock;

enum Tag : int {
  kTagConfig = 1,  // coordinator -> all (broadcast)
  kTagReady = 2,   // worker -> coordinator: give me work (empty)
  kTagResult = 3,  // worker -> coordinator: an encoded BlockResult, and give me work
  kTagAssign = 4,  // coordinator -> worker: AssignMsg
  kTagStop = 5,    // coordinator -> worker: sampling over
};

struct AssignMsg {
  std::uint32_t stage;
  std::uint32_t pad;
  std::uint64_t block;
  double gamma, d_col, d_sta;
};

void bcastBytes(std::vector<unsigned char>& buf, int root) {
  unsigned long long n = buf.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, root, MPI_COMM_WORLD);
  buf.resize(n);
  // Chunks below 2^31 bytes.
  for (std::size_t off = 0; off < n; off += (1u << 30)) {
    const int len = static_cast<int>(std::min<std::size_t>(1u << 30, n - off));
    MPI_Bcast(buf.data() + off, len, MPI_BYTE, root, MPI_COMM_WORLD);
  }
}

template <class T>
void bcastVector(std::vector<T>& v, int root) {
  std::vector<unsigned char> b;
  if (!v.empty())
    b.assign(reinterpret_cast<unsigned char*>(v.data()),
             reinterpret_cast<unsigned char*>(v.data()) + v.size() * sizeof(T));
  bcastBytes(b, root);
  v.resize(b.size() / sizeof(T));
  if (!b.empty()) std::memcpy(v.data(), b.data(), b.size());
}

/// --control FILE: "gamma=0.5", "d_col_mm=1.2", "d_sta_deg=4" lines; applied to the current
/// stage's later blocks when the file changes.
struct Control {
  std::string path;
  long long mtime = 0;
  bool poll(StageSpec& spec) {
    if (path.empty()) return false;
    struct stat st {};
    if (stat(path.c_str(), &st) != 0 || st.st_mtime == mtime) return false;
    mtime = st.st_mtime;
    std::ifstream f(path);
    std::string line;
    bool changed = false;
    while (std::getline(f, line)) {
      const auto eq = line.find('=');
      if (eq == std::string::npos) continue;
      const std::string key = line.substr(0, eq);
      const double v = std::atof(line.c_str() + eq + 1);
      if (key == "gamma" && v > 0 && v <= 1) spec.gamma = v, changed = true;
      if (key == "d_col_mm") spec.thresholds.d_col = v * 1e-3, changed = true;
      if (key == "d_sta_deg") spec.thresholds.d_sta = ctr::core::degToRad(v), changed = true;
    }
    return changed;
  }
};

int coordinator(const BuildCliOptions& o, int world, const std::string& control_path,
                std::uint64_t distributed_min) {
  SceneBuildDefaults defaults;
  SamplingProblem problem = problemForScene(o.scene, &defaults);
  BuildRequest q = makeBuildRequest(o, defaults);
  q.ranks = world;
  q.threads = o.threads;
  printBuildProgress(q, o.quiet);
  const std::atomic<bool>* stop = ctr::core::stopOnSignals();
  q.stop = stop;
  std::vector<unsigned char> cfg;
  int go = 1;
  if (!o.force && alreadyBuilt(problem, q)) {
    std::printf("%s already holds this roadmap (use --force to rebuild)\n", o.out.c_str());
    go = 0;
  }
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!go) return 0;
  BlockLedger ledger(q.stages, q.random.block_size);
  Journal::Header h{problem.robot_hash, problem.scene_hash, problem.dims, q.random, q.stages};
  Journal journal(journalPath(q.out_path), h, ledger);
  q.random = h.random;
  // Configuration: scene name, then the journal header (identity, random stream, schedule).
  cfg.assign(o.scene.begin(), o.scene.end());
  cfg.push_back('\0');
  const auto hdr = encodeJournalHeader(h);
  cfg.insert(cfg.end(), hdr.begin(), hdr.end());
  bcastBytes(cfg, 0);

  Control control{control_path};
  std::vector<StageSpec> live = q.stages;  // what assignments carry (control may change it)
  const auto t0 = Clock::now();
  auto last_sync = Clock::now(), last_tick = Clock::now(), last_progress = Clock::now();
  int active = world - 1;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> in_flight(world, {~0u, 0});
  std::vector<unsigned char> buf;
  std::uint32_t tick_stage = ledger.currentStage();
  ProgressFn progress = q.progress;
  std::uint64_t last_eval = 0;
  while (active > 0) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    } else {
      int count = 0;
      MPI_Get_count(&st, MPI_BYTE, &count);
      buf.resize(static_cast<std::size_t>(count));
      MPI_Recv(buf.data(), count, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      if (st.MPI_TAG == kTagResult) {
        BlockResult r;
        if (decodeBlock(buf.data(), buf.size(), problem.dims, r)) {
          journal.appendBlock(r);  // saved before anything else: a lost rank loses nothing
          ledger.submit(std::move(r));
        } else {
          std::fprintf(stderr, "coordinator: malformed result from rank %d ignored\n",
                       st.MPI_SOURCE);
        }
      }
      if (!ledger.done() && control.poll(live[ledger.currentStage()])) {
        std::fprintf(stderr,
                     "\ncoordinator: stage %u now gamma %.3f, d_col %.2f mm, d_sta %.2f deg\n",
                     ledger.currentStage(), live[ledger.currentStage()].gamma,
                     live[ledger.currentStage()].thresholds.d_col * 1e3,
                     ctr::core::radToDeg(live[ledger.currentStage()].thresholds.d_sta));
      }
      BlockLedger::Assignment a;
      if (!ctr::core::stopRequested(stop)) a = ledger.next();
      if (a.valid) {
        const StageSpec& s = live[a.stage];
        AssignMsg m{a.stage, 0, a.block, s.gamma, s.thresholds.d_col, s.thresholds.d_sta};
        MPI_Send(&m, sizeof m, MPI_BYTE, st.MPI_SOURCE, kTagAssign, MPI_COMM_WORLD);
        in_flight[st.MPI_SOURCE] = {a.stage, a.block};
      } else {
        MPI_Send(nullptr, 0, MPI_BYTE, st.MPI_SOURCE, kTagStop, MPI_COMM_WORLD);
        --active;
      }
    }
    if (ctr::core::secondsSince(last_tick) >= 0.5 || active == 0) {
      const double dt = ctr::core::secondsSince(last_tick);
      last_tick = Clock::now();
      ledger.addWall(tick_stage, dt);
      journal.appendWall(tick_stage, dt);
      if (ctr::core::secondsSince(last_sync) >= q.sync_interval_s) {
        journal.sync();
        last_sync = Clock::now();
      }
      const std::uint32_t s =
          ledger.done() ? static_cast<std::uint32_t>(q.stages.size() - 1) : ledger.currentStage();
      tick_stage = s;
      if (progress && ctr::core::secondsSince(last_progress) >= 0.5) {
        last_progress = Clock::now();
        Progress p;
        p.stage = s;
        p.num_stages = static_cast<std::uint32_t>(q.stages.size());
        p.gamma = q.stages[s].gamma;
        p.accepted = std::min<std::uint64_t>(ledger.acceptedSoFar(s), q.stages[s].count);
        p.target = q.stages[s].count;
        p.evaluated = ledger.evaluatedSoFar(s);
        p.elapsed_s = ctr::core::secondsSince(t0);
        std::uint64_t eval = 0;
        for (std::uint32_t k = 0; k < q.stages.size(); ++k) eval += ledger.evaluatedSoFar(k);
        p.samples_per_s = static_cast<double>(eval - last_eval) / dt;
        last_eval = eval;
        p.final = active == 0;
        progress(p);
      }
    }
  }
  journal.sync();
  const bool complete = ledger.done();
  int phase = complete ? 1 : 0;
  MPI_Bcast(&phase, 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<StageStats> stats = ledger.stats();
  for (std::size_t s = 0; s < stats.size(); ++s) {  // what was actually used
    stats[s].gamma = q.stages[s].gamma;
  }
  std::printf("%s", formatSummary(stats).c_str());
  if (!complete) {
    std::fprintf(stderr, "interrupted: saved in %s; re-run the same command to resume\n",
                 journal.path().c_str());
    return 130;
  }
  VertexSet v = ledger.assemble(problem.dims);
  // The goal stage on the coordinator's thread: it reads only the assembled vertices and draws
  // from its own streams, so it adds the same vertices as a threaded build.
  std::vector<VertexLink> links;
  const bool goal_done = appendGoalStage(problem, q, v, stats, links);
  BuildInfo info;
  info.ranks = static_cast<std::uint32_t>(world);
  info.threads = static_cast<std::uint32_t>(ctr::core::resolveThreads(o.threads));
  for (const auto& s : stats) info.sampling_s += s.wall_s;
  // Local planning across ranks when large, else on this rank's threads.
  int distributed = (goal_done && world > 1 && v.size() >= distributed_min) ? 1 : 0;
  MPI_Bcast(&distributed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!goal_done) {  // stopped in the goal stage: the workers end with the local branch
    std::fprintf(stderr, "interrupted: saved in %s; re-run the same command to resume\n",
                 journal.path().c_str());
    return 130;
  }
  if (!distributed) {
    const BuildReport rep = finishRoadmap(problem, q, v, stats, info, links);
    if (!rep.complete) {
      std::fprintf(stderr, "interrupted: saved in %s; re-run the same command to resume\n",
                   journal.path().c_str());
      return 130;
    }
    std::printf("vertices %llu, edges %llu on %d ranks; wrote %s\n",
                static_cast<unsigned long long>(rep.vertices),
                static_cast<unsigned long long>(rep.edges), world, o.out.c_str());
    return 0;
  }
  auto tc = Clock::now();
  MPI_Bcast(&q.edges, sizeof(EdgeParams), MPI_BYTE, 0, MPI_COMM_WORLD);
  bcastVector(v.phi, 0);
  bcastVector(v.alpha_tip, 0);
  bcastVector(v.alpha_base, 0);
  bcastVector(v.tip, 0);
  const Centrelines c = computeCentrelines(problem, v, o.threads);
  info.centreline_s = ctr::core::secondsSince(tc);
  auto te = Clock::now();
  const CandidateIndex index(v, q.edges);
  const std::size_t n = v.size();
  const std::size_t lo = 0, hi = n / world;
  PlannerStats ps;
  Selection mine = selectNeighbours(v, c, index, q.edges, lo, hi, o.threads, &ps);
  Selection all;
  all.k_e = q.edges.k_e;
  all.first = 0;
  const std::size_t slots = 8 * static_cast<std::size_t>(q.edges.k_e);
  all.ids = std::move(mine.ids);
  all.weights = std::move(mine.weights);
  all.ids.resize(n * slots);
  all.weights.resize(n * slots);
  for (int r = 1; r < world; ++r) {
    const std::size_t rlo = n * r / world, rhi = n * (r + 1) / world;
    const std::size_t cnt = (rhi - rlo) * slots;
    for (std::size_t off = 0; off < cnt; off += (1u << 28)) {
      const int len = static_cast<int>(std::min<std::size_t>(1u << 28, cnt - off));
      MPI_Recv(all.ids.data() + rlo * slots + off, len, MPI_UINT32_T, r, 10, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
      MPI_Recv(all.weights.data() + rlo * slots + off, len, MPI_FLOAT, r, 11, MPI_COMM_WORLD,
               MPI_STATUS_IGNORE);
    }
    unsigned long long counts[3];
    MPI_Recv(counts, 3, MPI_UNSIGNED_LONG_LONG, r, 12, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    ps.candidates += counts[0];
    ps.passed += counts[1];
    ps.selected += counts[2];
  }
  CsrGraph g = selectionGraph(all, n, q.edges.rule, &ps);
  g = addLinks(g, v, c, q.edges, links);  // the goal stage's walk links, as in finishRoadmap
  ps.edges = g.numEdges();
  info.edges_s = ctr::core::secondsSince(te);
  info.planner = ps;
  info.total_s = info.sampling_s + info.centreline_s + info.edges_s;
  RoadmapContents rc = roadmapContents(problem, q.random, q.edges, stats, v, g, info);
  rc.goal_hash = goalHash(problem, q.goal);
  writeRoadmap(q.out_path, rc);
  ::unlink(journalPath(q.out_path).c_str());
  std::printf("vertices %zu, edges %llu (local planning on %d ranks, %.1f s); wrote %s\n", n,
              static_cast<unsigned long long>(g.numEdges()), world, info.edges_s, o.out.c_str());
  return 0;
}

int worker(const BuildCliOptions& o, int rank, int world) {
  int go = 0;
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!go) return 0;
  std::vector<unsigned char> cfg;
  bcastBytes(cfg, 0);
  const auto z = std::find(cfg.begin(), cfg.end(), '\0');
  const std::string scene(cfg.begin(), z);
  Journal::Header h;
  if (z == cfg.end() ||
      !decodeJournalHeader(&*(z + 1), static_cast<std::size_t>(cfg.end() - z - 1), h)) {
    std::fprintf(stderr, "rank %d: malformed configuration\n", rank);
    MPI_Abort(MPI_COMM_WORLD, 3);
  }
  const SamplingProblem problem = problemForScene(scene, nullptr);
  if (problem.robot_hash != h.robot_hash || problem.scene_hash != h.scene_hash ||
      !(problem.dims == h.dims)) {
    std::fprintf(stderr,
                 "rank %d: scene '%s' loads differently here than on the coordinator "
                 "(robot or anatomy hash differs); same files on every node?\n",
                 rank, scene.c_str());
    MPI_Abort(MPI_COMM_WORLD, 3);
  }
  auto evaluator = problem.make_evaluator();
  MPI_Send(nullptr, 0, MPI_BYTE, 0, kTagReady, MPI_COMM_WORLD);
  while (true) {
    MPI_Status st;
    AssignMsg m{};
    MPI_Recv(&m, sizeof m, MPI_BYTE, 0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
    if (st.MPI_TAG == kTagStop) break;
    StageSpec spec{m.gamma, 0, {m.d_col, m.d_sta}};
    const BlockResult r = evaluateBlock(problem, *evaluator, h.random, spec, m.stage, m.block);
    const auto bytes = encodeBlock(r, problem.dims);
    MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kTagResult, MPI_COMM_WORLD);
  }
  int phase = 0;
  MPI_Bcast(&phase, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!phase) return 0;
  int distributed = 0;
  MPI_Bcast(&distributed, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!distributed) return 0;
  VertexSet v;
  v.dims = problem.dims;
  EdgeParams ep;
  MPI_Bcast(&ep, sizeof(EdgeParams), MPI_BYTE, 0, MPI_COMM_WORLD);
  bcastVector(v.phi, 0);
  bcastVector(v.alpha_tip, 0);
  bcastVector(v.alpha_base, 0);
  bcastVector(v.tip, 0);
  const std::size_t n = v.tip.size() / 3;
  v.d_col.assign(n, 0);  // sizes only (size() reads d_col)
  v.d_sta.assign(n, 0);
  v.stage.assign(n, 0);
  const Centrelines c = computeCentrelines(problem, v, o.threads);
  const CandidateIndex index(v, ep);
  const std::size_t lo = n * rank / world, hi = n * (rank + 1) / world;
  PlannerStats ps;
  Selection sel = selectNeighbours(v, c, index, ep, lo, hi, o.threads, &ps);
  const std::size_t cnt = sel.ids.size();
  for (std::size_t off = 0; off < cnt; off += (1u << 28)) {
    const int len = static_cast<int>(std::min<std::size_t>(1u << 28, cnt - off));
    MPI_Send(sel.ids.data() + off, len, MPI_UINT32_T, 0, 10, MPI_COMM_WORLD);
    MPI_Send(sel.weights.data() + off, len, MPI_FLOAT, 0, 11, MPI_COMM_WORLD);
  }
  unsigned long long counts[3] = {ps.candidates, ps.passed, ps.selected};
  MPI_Send(counts, 3, MPI_UNSIGNED_LONG_LONG, 0, 12, MPI_COMM_WORLD);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, world = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world);
  BuildCliOptions o;
  std::string gamma_text, control;
  std::uint64_t distributed_min = 200000;
  CLI::App app{"ctrguide-mpi: roadmap build across MPI ranks (rank 0 coordinates)"};
  app.add_option("--scene", o.scene, "Scene YAML, 'default' or 'synthetic'");
  app.add_option("--out", o.out, "Output roadmap file (.rmap)")->required();
  app.add_option("--vertices", o.vertices, "Total vertices (default 209,715 per gamma value)");
  app.add_option(
      "--gamma", gamma_text,
      "gamma_phi schedule, comma separated (default: the scene's, else 0.25,0.3,0.35,0.5,1.0)");
  app.add_option("--seed", o.seed, "Seed for a reproducible build");
  app.add_option("--threads", o.threads, "Threads per rank for local planning (0: all)");
  app.add_option("--d-col-mm", o.d_col_mm, "d_col threshold [mm]");
  app.add_option("--d-sta-deg", o.d_sta_deg, "d_sta threshold [deg]");
  app.add_option("--k-e", o.k_e, "Edges kept per octant");
  app.add_option("--eps-cl-mm", o.eps_cl_mm, "h_cl threshold [mm]");
  app.add_flag("--bridges,!--no-bridges", o.bridges,
               "the goal stage's bridges (docs/roadmap.md; the default, --no-bridges: without)");
  std::string edges_text;
  app.add_option("--edges", edges_text, "which selections become edges: mutual or union");
  app.add_option("--max-candidates", o.max_candidates, "Nearest tips per vertex (0: all)");
  app.add_option("--block-size", o.block_size, "Samples per work block (one batch)");
  app.add_option("--control", control,
                 "File polled by the coordinator: gamma=, d_col_mm=, d_sta_deg= lines change "
                 "the current stage while workers run");
  app.add_option("--distributed-edges-min", distributed_min,
                 "Plan edges across ranks from this many vertices on");
  app.add_flag("--force", o.force, "Rebuild even if --out already holds this roadmap");
  app.add_flag("--quiet", o.quiet, "No progress output");
  int rc = 0;
  try {
    app.parse(argc, argv);
    if (!edges_text.empty()) o.edge_rule = parseEdgeRule(edges_text);
    if (!gamma_text.empty()) {
      o.gammas.clear();
      std::stringstream ss(gamma_text);
      std::string item;
      while (std::getline(ss, item, ',')) o.gammas.push_back(std::stod(item));
    }
    if (world < 2) {
      if (rank == 0)
        std::fprintf(stderr,
                     "ctrguide-mpi needs at least 2 ranks (a coordinator "
                     "and a worker); use `ctrguide roadmap build` on one machine\n");
      MPI_Finalize();
      return 2;
    }
    if (rank != 0) o.quiet = true;
    rc = rank == 0 ? coordinator(o, world, control, distributed_min) : worker(o, rank, world);
  } catch (const CLI::ParseError& e) {
    rc = rank == 0 ? app.exit(e) : 2;
    if (rc != 0) rc = 2;
    MPI_Finalize();
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: error: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Finalize();
  return rc;
}
