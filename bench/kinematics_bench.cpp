// Kinematics speed (issue 2). Google Benchmark for means; `--percentiles` times single calls for
// medians and tails; `--table3` reproduces the paper's Table III grid.
//   build/release/bench/bench_kinematics --benchmark_repetitions=5
//   build/release/bench/bench_kinematics --percentiles
//   build/release/bench/bench_kinematics --table3 [--max 1000000]
//   build/release/bench/bench_kinematics --stability [N]   (d_sta forms on N uniform samples)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "ctr/config/robot_file.h"
#include "ctr/core/units.h"
#include "ctr/kinematics/stability.h"
#include "ctr/kinematics/tip_to_base.h"

namespace ctr::kinematics {
namespace {

// The default robot (config/robots/paper-table2.yaml, embedded at build time).
const RobotModel& robot() {
  static const std::shared_ptr<const RobotModel> m = config::loadDefaultRobot();
  return *m;
}

struct Sample {
  Eigen::VectorXd s_end, tip, base;
};

// Uniform samples (SPEC 3, gamma = 1): phi = u phi_max, alpha^T = 2 pi (u - 1/2).
const std::vector<Sample>& samples() {
  static const std::vector<Sample> s = [] {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Sample> out;
    KinematicsData d(robot());
    PassOptions o;
    for (int i = 0; i < 1024; ++i) {
      Eigen::VectorXd phi(3), tip(4);
      for (int k = 0; k < 3; ++k) phi[k] = u(rng) * robot().section(k).phi_max;
      for (int j = 0; j < 4; ++j) tip[j] = 2 * core::kPi * (u(rng) - 0.5);
      Sample smp{robot().tubeEndsFromPhi(phi), tip, {}};
      solveTipToBase(robot(), smp.s_end, smp.tip, o, d);
      if (d.S <= 0) continue;  // base-to-tip benchmarks need a stable root to come back to
      smp.base = d.alpha_base;
      out.push_back(smp);
    }
    return out;
  }();
  return s;
}

void BM_TipToBaseShape(benchmark::State& st) {
  KinematicsData d(robot());
  PassOptions o;
  o.arc_step = st.range(0) * 1e-4;
  o.jacobian = false;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& s = samples()[i++ % samples().size()];
    solveTipToBase(robot(), s.s_end, s.tip, o, d);
    benchmark::DoNotOptimize(d.p_BTip);
  }
}
BENCHMARK(BM_TipToBaseShape)->Arg(10)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_TipToBaseShapeJacobian(benchmark::State& st) {
  KinematicsData d(robot());
  PassOptions o;
  o.arc_step = 1e-3;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& s = samples()[i++ % samples().size()];
    solveTipToBase(robot(), s.s_end, s.tip, o, d);
    benchmark::DoNotOptimize(d.S);
  }
}
BENCHMARK(BM_TipToBaseShapeJacobian)->Unit(benchmark::kMicrosecond);

// Warm start: the previous solution after the command moved by 0.01 rad on every tube (a
// 1 kHz command stream moves far less).
void BM_BaseToTipWarm(benchmark::State& st) {
  KinematicsData d(robot());
  BvpOptions o;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& s = samples()[i++ % samples().size()];
    st.PauseTiming();
    const Eigen::VectorXd base = s.base.array() + 0.01;
    st.ResumeTiming();
    benchmark::DoNotOptimize(solveBaseToTip(robot(), s.s_end, base, s.tip, o, d));
  }
}
BENCHMARK(BM_BaseToTipWarm)->Unit(benchmark::kMicrosecond);

void BM_BaseToTipCold(benchmark::State& st) {
  KinematicsData d(robot());
  BvpOptions o;
  const Eigen::VectorXd none;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& s = samples()[i++ % samples().size()];
    benchmark::DoNotOptimize(solveBaseToTip(robot(), s.s_end, s.base, none, o, d));
  }
}
BENCHMARK(BM_BaseToTipCold)->Unit(benchmark::kMicrosecond);

void BM_StabilityReference(benchmark::State& st) {
  StabilityData d(robot());
  StabilityOptions o;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& s = samples()[i++ % samples().size()];
    benchmark::DoNotOptimize(stabilityReference(robot(), s.s_end, s.tip, o, d));
  }
}
BENCHMARK(BM_StabilityReference)->Unit(benchmark::kMicrosecond);

void BM_StabilityFast(benchmark::State& st) {
  StabilityData d(robot());
  StabilityOptions o;
  std::size_t i = 0;
  for (auto _ : st) {
    const Sample& s = samples()[i++ % samples().size()];
    benchmark::DoNotOptimize(stabilityFast(robot(), s.s_end, s.tip, o, d));
  }
}
BENCHMARK(BM_StabilityFast)->Unit(benchmark::kMicrosecond);

// Per-call timing: median, p99, max over many calls.
void percentiles(const char* name, int calls, const std::function<void(int)>& fn) {
  std::vector<double> t(calls);
  for (int i = 0; i < std::min(calls, 200); ++i) fn(i);  // warm caches
  for (int i = 0; i < calls; ++i) {
    const auto a = std::chrono::steady_clock::now();
    fn(i);
    const auto b = std::chrono::steady_clock::now();
    t[i] = std::chrono::duration<double, std::micro>(b - a).count();
  }
  std::sort(t.begin(), t.end());
  std::printf("| %-40s | %8.2f | %8.2f | %8.2f | %d |\n", name, t[calls / 2],
              t[static_cast<int>(calls * 0.99)], t.back(), calls);
}

void runPercentiles() {
  const auto& S = samples();
  KinematicsData d(robot());
  StabilityData sd(robot());
  PassOptions shape;
  shape.jacobian = false;
  PassOptions full;
  BvpOptions bvp;
  StabilityOptions so;
  const Eigen::VectorXd none;
  std::printf("| call (default robot, eps_Arc 1 mm) | median us | p99 us | max us | calls |\n");
  std::printf("|---|---|---|---|---|\n");
  percentiles("tip-to-base pass + shape", 20000, [&](int i) {
    const Sample& s = S[i % S.size()];
    solveTipToBase(robot(), s.s_end, s.tip, shape, d);
  });
  percentiles("tip-to-base pass + shape + J_TB", 20000, [&](int i) {
    const Sample& s = S[i % S.size()];
    solveTipToBase(robot(), s.s_end, s.tip, full, d);
  });
  std::vector<Eigen::VectorXd> moved(S.size());
  for (std::size_t i = 0; i < S.size(); ++i) moved[i] = S[i].base.array() + 0.01;
  percentiles("base-to-tip, warm start (0.01 rad step)", 20000, [&](int i) {
    const Sample& s = S[i % S.size()];
    solveBaseToTip(robot(), s.s_end, moved[i % S.size()], s.tip, bvp, d);
  });
  percentiles("base-to-tip, cold start (with restarts)", 5000, [&](int i) {
    const Sample& s = S[i % S.size()];
    solveBaseToTip(robot(), s.s_end, s.base, none, bvp, d);
  });
  percentiles("d_sta reference sweep (2 mm, 1 deg)", 2000, [&](int i) {
    const Sample& s = S[i % S.size()];
    stabilityReference(robot(), s.s_end, s.tip, so, sd);
  });
  percentiles("d_sta fast (2 mm, 1 deg)", 5000, [&](int i) {
    const Sample& s = S[i % S.size()];
    stabilityFast(robot(), s.s_end, s.tip, so, sd);
  });
  percentiles("d_sta >= 5 deg? (early exit)", 5000, [&](int i) {
    const Sample& s = S[i % S.size()];
    stabilityAtLeast(robot(), s.s_end, s.tip, 5 * core::kPi / 180, so, sd);
  });
}

// --stability N: the stability forms on N uniform seeded samples (all of them, stable or not),
// per-call median and p99, and their agreement with the reference sweep.
void runStability(int n) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  struct Config {
    Eigen::VectorXd s_end, tip;
    double ref;
  };
  std::vector<Config> c;
  StabilityData sd(robot());
  const StabilityOptions so;
  const double thres = 5 * core::kPi / 180;
  std::vector<double> t_ref, t_fast, t_early;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd phi(3), tip(4);
    for (int j = 0; j < 3; ++j) phi[j] = u(rng) * robot().section(j).phi_max;
    for (int j = 0; j < 4; ++j) tip[j] = 2 * core::kPi * (u(rng) - 0.5);
    const Eigen::VectorXd s_end = robot().tubeEndsFromPhi(phi);
    const auto a = std::chrono::steady_clock::now();
    const double ref = stabilityReference(robot(), s_end, tip, so, sd).d_sta;
    t_ref.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
    c.push_back({s_end, tip, ref});
  }
  int same_fast = 0, within = 0, same_early = 0;
  for (const Config& x : c) {
    auto a = std::chrono::steady_clock::now();
    const double fast = stabilityFast(robot(), x.s_end, x.tip, so, sd).d_sta;
    auto b = std::chrono::steady_clock::now();
    const bool early = stabilityAtLeast(robot(), x.s_end, x.tip, thres, so, sd).accepted;
    auto e = std::chrono::steady_clock::now();
    t_fast.push_back(std::chrono::duration<double, std::micro>(b - a).count());
    t_early.push_back(std::chrono::duration<double, std::micro>(e - b).count());
    same_fast += (fast >= thres) == (x.ref >= thres);
    within += std::abs(fast - x.ref) <= 0.1 * core::kPi / 180;
    same_early += early == (x.ref >= thres);
  }
  auto row = [&](const char* name, std::vector<double>& t, const std::string& agree) {
    std::sort(t.begin(), t.end());
    std::printf("| %-32s | %8.2f | %8.2f | %s |\n", name, t[t.size() / 2],
                t[static_cast<std::size_t>(t.size() * 0.99)], agree.c_str());
  };
  std::printf(
      "| %d uniform samples (seed 2024) | median us | p99 us | agreement with the reference |\n",
      n);
  std::printf("|---|---|---|---|\n");
  row("d_sta reference sweep", t_ref, "-");
  row("d_sta fast", t_fast,
      "decision (5 deg) " + std::to_string(same_fast) + "/" + std::to_string(n) +
          ", within 0.1 deg " + std::to_string(within) + "/" + std::to_string(n));
  row("d_sta >= 5 deg? (early exit)", t_early,
      "decision " + std::to_string(same_early) + "/" + std::to_string(n));
}

void runTable3(long max_n) {
  KinematicsData d(robot(), 1e-4);
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> u(0, 1);
  std::printf("| configurations | eps_Arc 1 mm [ms] | eps_Arc 0.1 mm [ms] |\n|---|---|---|\n");
  for (long n = 1000; n <= max_n; n *= 10) {
    double ms[2];
    for (int k = 0; k < 2; ++k) {
      PassOptions o;
      o.arc_step = k == 0 ? 1e-3 : 1e-4;
      o.jacobian = false;
      Eigen::VectorXd phi(3), tip(4);
      const auto a = std::chrono::steady_clock::now();
      for (long i = 0; i < n; ++i) {
        for (int j = 0; j < 3; ++j) phi[j] = u(rng) * robot().section(j).phi_max;
        for (int j = 0; j < 4; ++j) tip[j] = 2 * core::kPi * (u(rng) - 0.5);
        solveTipToBase(robot(), robot().tubeEndsFromPhi(phi), tip, o, d);
        benchmark::DoNotOptimize(d.p_BTip);
      }
      ms[k] =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
    }
    std::printf("| %ld | %.0f | %.0f |\n", n, ms[0], ms[1]);
  }
}

}  // namespace
}  // namespace ctr::kinematics

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--percentiles") == 0) {
      ctr::kinematics::runPercentiles();
      return 0;
    }
    if (std::strcmp(argv[i], "--stability") == 0) {
      ctr::kinematics::runStability(i + 1 < argc ? std::atoi(argv[i + 1]) : 20000);
      return 0;
    }
    if (std::strcmp(argv[i], "--table3") == 0) {
      long max_n = 1000000;
      if (i + 2 < argc && std::strcmp(argv[i + 1], "--max") == 0) max_n = std::atol(argv[i + 2]);
      ctr::kinematics::runTable3(max_n);
      return 0;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
