// IK benchmarks (docs/benchmarks.md (IK section)).
//   bench_ik [Google Benchmark flags]   : J_damp step, cost evaluation, tip-to-base pass.
//   bench_ik --trajectory [--duration-s 60] [--speed-mm-s 5] [--threads N] [--seed S]
//            [--scene FILE]
//     drives an IkPool in real time with a 1 kHz "haptic" thread (absolute-deadline sleeps)
//     moving the set-point along a scripted path through the default scene (or the fake sphere
//     cavity when the scene module is not built) and reports dP_IK (inter-quartile mean of
//     ||P_ee - P_sp|| over the ticks), metric vi (mean time between cost improvements) and each
//     optimiser's share of the wins. The path: tips of a chain of safe configurations (a smooth
//     random walk in (phi, alpha^T) kept at d_col > 1.5 mm and d_sta > 8 deg), so that every
//     set-point is reachable by construction; walked at constant speed.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "ctr/ik/cost.h"
#include "ctr/ik/optimizer.h"
#include "ctr/ik/pool.h"
#include "ctr/kinematics/robot_model.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"
#ifdef CTR_IK_HAS_SCENE
#include "ctr/ik/scene_collision.h"
#include "ctr/scene/scene.h"
#else
#include "../tests/ik/test_problem.h"  // the paper's robot in the tests' sphere cavity
#endif

namespace {

using namespace ctr;
using ik::kPi;

struct BenchProblem {
  std::shared_ptr<const ik::IkProblem> problem;
  std::string description;
};

BenchProblem makeProblem(const std::string& scene_path) {
  BenchProblem b;
#ifdef CTR_IK_HAS_SCENE
  const scene::Scene sc = scene_path.empty() ? scene::defaultScene() : scene::loadScene(scene_path);
  b.problem = ik::makeSceneProblem(sc);
  b.description = "scene '" + sc.name + "' (" + sc.source + ")";
#else
  if (!scene_path.empty())
    std::fprintf(stderr, "warning: built without ctr_scene; --scene ignored\n");
  b.problem = ik::testing::makeSphereProblem();  // the IK tests' fixture
  b.description = "paper-table2 robot in the fake sphere cavity (ctr_scene not built)";
#endif
  return b;
}

const ik::IkProblem& benchProblem() {
  static const BenchProblem b = makeProblem("");
  return *b.problem;
}

Eigen::VectorXd homeQ(const ik::IkProblem& prob) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(prob.numVariables());
  q.head(3) << 6e-3, 20e-3, 25e-3;
  return q;
}

bool clear(const ik::Evaluation& e) { return e.d_col > 1.5e-3 && e.d_sta > 8 * ik::kDegToRad; }

/// A safe start near home: home itself if clear, else a seeded search.
Eigen::VectorXd safeStart(const ik::IkProblem& prob, std::mt19937& rng, ik::CostData& data) {
  Eigen::VectorXd q = homeQ(prob);
  if (clear(ik::evaluate(prob, Eigen::Vector3d::Zero(), q, data))) return q;
  std::uniform_real_distribution<double> u(0, 1);
  for (int t = 0; t < 100000; ++t) {
    for (int k = 0; k < prob.robot->numSections(); ++k)
      q[k] = u(rng) * prob.robot->section(k).phi_max;
    for (int i = 0; i < prob.robot->numTubes(); ++i)
      q[prob.robot->numSections() + i] = (2 * u(rng) - 1) * 0.3;  // nearly aligned tubes
    if (clear(ik::evaluate(prob, Eigen::Vector3d::Zero(), q, data))) return q;
  }
  return Eigen::VectorXd();
}

// ---------------------------------------------------------------- Google Benchmark cases
/// Per-call wall-clock percentiles [us] as counters (the machine is shared: read them with the
/// CPU time Google Benchmark reports).
void percentileCounters(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
}
using BenchClock = std::chrono::steady_clock;
void BM_TipToBasePassFk(benchmark::State& state) {
  const ik::IkProblem& prob = benchProblem();
  ik::CostData d(prob);
  const Eigen::VectorXd q = homeQ(prob);
  prob.robot->tubeEndsFromPhi(q.data(), d.s_end.data());
  kinematics::PassOptions po;
  po.arc_step = prob.params.arc_step_fk;
  for (auto _ : state) {
    kinematics::solveTipToBase(*prob.robot, d.s_end, q.tail(prob.robot->numTubes()), po, d.kin);
    benchmark::DoNotOptimize(d.kin.p_BTip);
  }
}
BENCHMARK(BM_TipToBasePassFk)->Unit(benchmark::kMicrosecond);

/// The cost benchmarks' configurations: 64 seeded perturbations of a safe start near home
/// (near stable configurations, as the IK meets them while tracking).
struct CostSamples {
  Eigen::VectorXd q0;
  std::vector<Eigen::VectorXd> qs;
};
CostSamples costSamples(const ik::IkProblem& prob, ik::CostData& d) {
  CostSamples c;
  std::mt19937 rng(5);
  c.q0 = safeStart(prob, rng, d);
  std::normal_distribution<double> g(0, 1);
  for (int i = 0; i < 64; ++i) {
    Eigen::VectorXd q = c.q0;
    for (int k = 0; k < q.size(); ++k) q[k] += (k < 3 ? 1e-3 : 0.05) * g(rng);
    c.qs.push_back(q);
  }
  return c;
}

void BM_CostEvaluation(benchmark::State& state) {
  auto prob = std::make_shared<ik::IkProblem>(benchProblem());
  prob->params.stability = static_cast<ik::StabilityMode>(state.range(0));
  ik::CostData d(*prob);
  const CostSamples cs = costSamples(*prob, d);
  const Eigen::VectorXd& q0 = cs.q0;
  const std::vector<Eigen::VectorXd>& qs = cs.qs;
  const Eigen::Vector3d p = ik::evaluate(*prob, Eigen::Vector3d::Zero(), q0, d).p_WTip;
  std::size_t i = 0;
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = BenchClock::now();
    benchmark::DoNotOptimize(ik::evaluate(*prob, p, qs[i++ % qs.size()], d));
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(BenchClock::now() - t0).count());
  }
  percentileCounters(state, us);
  state.SetLabel(state.range(0) == 0   ? "reference d_sta"
                 : state.range(0) == 1 ? "stabilityFast"
                                       : "gated (default)");
}
BENCHMARK(BM_CostEvaluation)->Arg(2)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

/// The three parts of one cost evaluation on the same configurations, each on its own:
/// 0 the tip-to-base pass at eps_Arc,FK with J_TB and shape, 1 the collision distance of its
/// shape, 2 stabilityFast at eps_Arc,Sta / eps_alpha,Sta. (The evaluation adds the ramps.)
void BM_CostPart(benchmark::State& state) {
  const ik::IkProblem& prob = benchProblem();
  ik::CostData d(prob);
  const CostSamples cs = costSamples(prob, d);
  const kinematics::RobotModel& model = *prob.robot;
  const int ns = model.numSections(), nt = model.numTubes();
  struct Config {
    Eigen::VectorXd s_end, tip;
  };
  std::vector<Config> configs;
  for (const Eigen::VectorXd& q : cs.qs) {
    Config c{Eigen::VectorXd(nt), q.tail(nt)};
    Eigen::VectorXd phi = q.head(ns);
    for (int k = 0; k < ns; ++k) phi[k] = std::clamp(phi[k], 0.0, model.section(k).phi_max);
    model.tubeEndsFromPhi(phi.data(), c.s_end.data());
    configs.push_back(c);
  }
  kinematics::PassOptions fk;
  fk.arc_step = prob.params.arc_step_fk;
  kinematics::StabilityOptions so;
  so.arc_step = prob.params.arc_step_sta;
  so.angle_step = prob.params.angle_step_sta;
  const int part = static_cast<int>(state.range(0));
  std::size_t i = 0;
  for (auto _ : state) {
    const Config& c = configs[i++ % configs.size()];
    if (part == 0 || part == 1) {
      if (part == 1) state.PauseTiming();
      kinematics::solveTipToBase(model, c.s_end, c.tip, fk, d.kin);
      if (part == 1) state.ResumeTiming();
    }
    if (part == 1) benchmark::DoNotOptimize(prob.collision->distance(d.kin));
    if (part == 2)
      benchmark::DoNotOptimize(kinematics::stabilityFast(model, c.s_end, c.tip, so, d.sta));
  }
  state.SetLabel(part == 0   ? "FK pass (J_TB, shape)"
                 : part == 1 ? "collision distance"
                             : "stabilityFast");
}
BENCHMARK(BM_CostPart)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- trajectory mode
struct Args {
  double duration_s = 60;
  double speed_mm_s = 5;
  int threads = 0;
  unsigned seed = 1;
  std::string scene;
  std::string csv;
};

/// Chain of safe configurations whose tip polyline is at least `length` long.
void buildPath(const ik::IkProblem& prob, const Eigen::VectorXd& q0, double length,
               std::mt19937& rng, std::vector<Eigen::VectorXd>& qs,
               std::vector<Eigen::Vector3d>& tips, int max_fails = 200000) {
  ik::CostData d(prob);
  const int n = prob.numVariables(), ns = prob.robot->numSections();
  std::normal_distribution<double> g(0, 1);
  Eigen::VectorXd q = q0, v = Eigen::VectorXd::Zero(n);
  qs = {q};
  tips = {ik::evaluate(prob, Eigen::Vector3d::Zero(), q, d).p_WTip};
  double total = 0;
  int fails = 0;
  while (total < length && fails < max_fails) {
    // Smooth random walk: a velocity with inertia; joint steps ~0.15 mm / 0.3 deg.
    Eigen::VectorXd vn = v;
    for (int k = 0; k < n; ++k) vn[k] = 0.95 * v[k] + 0.3 * g(rng) * (k < ns ? 1.5e-4 : 5e-3);
    Eigen::VectorXd qn = q + vn;
    bool inside = true;
    for (int k = 0; k < ns; ++k)
      inside = inside && qn[k] >= 0 && qn[k] <= prob.robot->section(k).phi_max;
    const ik::Evaluation e = ik::evaluate(prob, Eigen::Vector3d::Zero(), qn, d);
    if (!inside || !clear(e)) {
      v = -0.5 * v;
      ++fails;
      continue;
    }
    const double step = (e.p_WTip - tips.back()).norm();
    v = vn;
    q = qn;
    if (step < 0.05e-3) continue;  // keep vertices 0.05..~1 mm apart
    total += step;
    qs.push_back(q);
    tips.push_back(e.p_WTip);
  }
}

// One J_damp step while tracking a set-point that moves 5 um per step (5 mm/s at 1 kHz) back
// and forth along a reachable path (tips of a chain of safe configurations), Jacobian refreshes
// amortised (they are part of the average, as in the paper's figure).
void BM_JdampStep(benchmark::State& state) {
  const ik::IkProblem& prob = benchProblem();
  ik::CostData d(prob);
  std::mt19937 rng(5);
  // Start at the given extension (percent of every phi_max), tubes aligned, or the nearest
  // clear configuration found by a seeded search around it.
  const double frac = static_cast<double>(state.range(0)) / 100.0;
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(prob.numVariables());
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 3000; ++t) {
    for (int k = 0; k < prob.robot->numSections(); ++k)
      q0[k] =
          std::clamp(frac + (t ? 0.15 * u(rng) : 0.0), 0.0, 1.0) * prob.robot->section(k).phi_max;
    const double base = t ? kPi * u(rng) : 0.0;
    for (int i = 0; i < prob.robot->numTubes(); ++i)
      q0[prob.robot->numSections() + i] = base + (t ? 0.2 * u(rng) : 0.0);
    if (clear(ik::evaluate(prob, Eigen::Vector3d::Zero(), q0, d))) break;
  }
  state.counters["tip_arc_mm"] = q0.head(prob.robot->numSections()).sum() * 1e3;
  std::vector<Eigen::VectorXd> qs;
  std::vector<Eigen::Vector3d> tips;
  buildPath(prob, q0, 0.01, rng, qs, tips, 3000);
  std::vector<Eigen::Vector3d> sp;  // resampled at 5 um
  for (std::size_t i = 1; i < tips.size(); ++i) {
    const double len = (tips[i] - tips[i - 1]).norm();
    const int m = std::max(1, static_cast<int>(len / 5e-6));
    for (int j = 0; j < m; ++j)
      sp.push_back(tips[i - 1] + (tips[i] - tips[i - 1]) * (double(j) / m));
  }
  if (sp.size() < 200) {
    // The safe walk found (almost) no step from here: track a 1 mm circle about the start tip
    // instead (5 um per step), which the redundant robot reaches locally.
    sp.clear();
    const int m = static_cast<int>(2 * kPi * 1e-3 / 5e-6);
    for (int j = 0; j < m; ++j) {
      const double a = 2 * kPi * j / m;
      sp.push_back(tips.front() + prob.X_WB.linear() * Eigen::Vector3d(1e-3 * (std::cos(a) - 1),
                                                                       1e-3 * std::sin(a), 0));
    }
  }
  Eigen::VectorXd q = q0;
  ik::OptimizerConfig c = ik::defaultConfigs().front();
  ik::JdampData jd(prob);
  long k = 0;
  double err = 0;
  const long n = static_cast<long>(sp.size());
  std::vector<double> us;
  us.reserve(1 << 20);
  for (auto _ : state) {
    const long j = k % (2 * n);
    const Eigen::Vector3d& p = sp[static_cast<std::size_t>(j < n ? j : 2 * n - 1 - j)];
    const auto t0 = BenchClock::now();
    err += ik::jdampStep(prob, c, p, q, jd);
    if (us.size() < us.capacity())
      us.push_back(std::chrono::duration<double, std::micro>(BenchClock::now() - t0).count());
    ++k;
  }
  percentileCounters(state, us);
  state.counters["passes/step"] = static_cast<double>(jd.passes) / static_cast<double>(k);
  state.counters["mean_err_um"] =
      benchmark::Counter(err / static_cast<double>(k) * 1e6, benchmark::Counter::kDefaults,
                         benchmark::Counter::kIs1000);
  state.counters["path_mm"] = static_cast<double>(sp.size()) * 5e-3;
}
BENCHMARK(BM_JdampStep)->Arg(35)->Arg(60)->Arg(85)->Unit(benchmark::kMicrosecond);

double interQuartileMean(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t a = v.size() / 4, b = v.size() - v.size() / 4;
  double s = 0;
  for (std::size_t i = a; i < b; ++i) s += v[i];
  return s / static_cast<double>(b - a);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

int runTrajectory(const Args& a) {
  const BenchProblem bp = makeProblem(a.scene);
  const ik::IkProblem& prob = *bp.problem;
  std::mt19937 rng(a.seed);
  ik::CostData d(prob);
  const Eigen::VectorXd q0 = safeStart(prob, rng, d);
  if (q0.size() == 0) {
    std::fprintf(stderr, "no safe start configuration found\n");
    return 1;
  }
  const double length = a.speed_mm_s * 1e-3 * a.duration_s;
  std::vector<Eigen::VectorXd> qs;
  std::vector<Eigen::Vector3d> tips;
  buildPath(prob, q0, length, rng, qs, tips);
  std::vector<double> cum(tips.size(), 0.0);
  for (std::size_t i = 1; i < tips.size(); ++i)
    cum[i] = cum[i - 1] + (tips[i] - tips[i - 1]).norm();
  std::printf("problem: %s\npath: %zu safe vertices, %.1f mm of tip path (wanted %.1f)\n",
              bp.description.c_str(), tips.size(), cum.back() * 1e3, length * 1e3);

  ik::PoolOptions po;
  po.num_threads = a.threads;
  ik::IkPool pool(bp.problem, q0, po);
  std::printf("pool: %d solver threads, %zu optimiser configurations; haptic thread 1 kHz\n",
              pool.numThreads(), po.configs.size());
  auto setpointAt = [&](double t) {
    const double s = std::min(cum.back(), a.speed_mm_s * 1e-3 * t);
    const std::size_t i = std::min<std::size_t>(
        std::upper_bound(cum.begin(), cum.end(), s) - cum.begin(), cum.size() - 1);
    if (i == 0) return tips[0];
    const double seg = cum[i] - cum[i - 1];
    const double w = seg > 0 ? (s - cum[i - 1]) / seg : 0;
    return Eigen::Vector3d((1 - w) * tips[i - 1] + w * tips[i]);
  };

  const long ticks = static_cast<long>(a.duration_s * 1000);
  std::vector<double> err(static_cast<std::size_t>(ticks), 0.0);
  std::vector<double> late_us(static_cast<std::size_t>(ticks), 0.0);
  std::vector<char> safe(static_cast<std::size_t>(ticks), 0);
  pool.setSetpoint(tips[0]);
  pool.start();
  std::thread haptic([&] {
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    const double t_start = next.tv_sec + next.tv_nsec * 1e-9;
    for (long k = 0; k < ticks; ++k) {
      const double t = static_cast<double>(k) * 1e-3;
      const Eigen::Vector3d p = setpointAt(t);
      pool.setSetpoint(p);
      const ik::IkSnapshot out = pool.output();
      err[k] = (Eigen::Vector3d(out.p_W_tip[0], out.p_W_tip[1], out.p_W_tip[2]) - p).norm();
      safe[k] = out.safe;
      next.tv_nsec += 1000000;
      if (next.tv_nsec >= 1000000000) {
        next.tv_nsec -= 1000000000;
        ++next.tv_sec;
      }
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
      }
      timespec now{};
      clock_gettime(CLOCK_MONOTONIC, &now);
      late_us[k] = ((now.tv_sec + now.tv_nsec * 1e-9) - (next.tv_sec + next.tv_nsec * 1e-9)) * 1e6;
      (void)t_start;
    }
  });
  haptic.join();
  pool.stop();
  const ik::PoolStatistics st = pool.statistics();

  long unsafe = 0;
  for (char s : safe) unsafe += !s;
  std::printf("\ndP_IK (inter-quartile mean of ||P_ee - P_sp||, %ld ticks): %.4f mm\n", ticks,
              interQuartileMean(err) * 1e3);
  std::printf("||P_ee - P_sp||: median %.4f mm, p90 %.4f mm, p99 %.4f mm, max %.4f mm\n",
              quantile(err, 0.5) * 1e3, quantile(err, 0.9) * 1e3, quantile(err, 0.99) * 1e3,
              quantile(err, 1.0) * 1e3);
  std::printf("ticks with an unsafe q_opt: %ld\n", unsafe);
  std::printf("haptic tick lateness: median %.0f us, p99 %.0f us, max %.0f us\n",
              quantile(late_us, 0.5), quantile(late_us, 0.99), quantile(late_us, 1.0));
  std::printf(
      "cost improvements: %ld of %ld reports; metric vi (mean time between "
      "improvements): %.2f ms\n",
      st.improvements, st.reports, st.meanTimeBetweenImprovements() * 1e3);
  std::printf(
      "\n| optimiser | runs | evals/run | longest run [ms] | reports | wins | share of wins |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const ik::OptimizerStats& s : st.optimizers) {
    std::printf("| %s | %ld | %.0f | %.1f | %ld | %ld | %.1f%% |\n", s.name.c_str(), s.runs,
                s.runs ? double(s.evaluations) / double(s.runs) : 0.0, s.max_run_s * 1e3, s.reports,
                s.wins, st.improvements ? 100.0 * double(s.wins) / double(st.improvements) : 0.0);
  }
  if (!a.csv.empty()) {
    std::ofstream f(a.csv);
    f << "t_s,error_mm,safe\n";
    for (long k = 0; k < ticks; ++k)
      f << k * 1e-3 << ',' << err[k] * 1e3 << ',' << int(safe[k]) << '\n';
  }
  return 0;
}

/// --cost-calls N: N default cost evaluations on BM_CostEvaluation's configurations and
/// nothing else, for instruction counts that do not depend on the machine's load:
///   valgrind --tool=callgrind bench_ik --cost-calls N   (minus the run with N = 0)
int runCostCalls(int calls) {
  const ik::IkProblem& prob = benchProblem();
  ik::CostData d(prob);
  const CostSamples cs = costSamples(prob, d);
  const Eigen::Vector3d p = ik::evaluate(prob, Eigen::Vector3d::Zero(), cs.q0, d).p_WTip;
  double sum = 0;
  for (int i = 0; i < calls; ++i) sum += ik::evaluate(prob, p, cs.qs[i % cs.qs.size()], d).cost;
  std::printf("%d cost evaluations, mean cost %.17g\n", calls, calls > 0 ? sum / calls : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  bool trajectory = false;
  int cost_calls = -1;
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", s.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (s == "--trajectory")
      trajectory = true;
    else if (s == "--duration-s")
      a.duration_s = std::stod(next());
    else if (s == "--speed-mm-s")
      a.speed_mm_s = std::stod(next());
    else if (s == "--threads")
      a.threads = std::stoi(next());
    else if (s == "--seed")
      a.seed = static_cast<unsigned>(std::stoul(next()));
    else if (s == "--scene")
      a.scene = next();
    else if (s == "--csv")
      a.csv = next();
    else if (s == "--cost-calls")
      cost_calls = std::stoi(next());
  }
  if (trajectory) return runTrajectory(a);
  if (cost_calls >= 0) return runCostCalls(cost_calls);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
