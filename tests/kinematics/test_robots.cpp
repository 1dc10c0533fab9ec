#include "test_robots.h"

#include <cmath>

#include "../support/test_seed.h"
#include "ctr/core/units.h"

namespace ctr::kinematics::test {

TubeParams makeTube(double length, double curved, double kappa, double od, double id) {
  TubeParams t;
  t.length = length;
  t.curved_length = curved;
  t.kappa = kappa;
  t.bending_stiffness = bendingStiffness(kE, od / 2, id / 2);
  t.torsional_stiffness = t.bending_stiffness / (1 + kNu);
  t.outer_radius = od / 2;
  t.inner_radius = id / 2;
  return t;
}

RobotModel oneTube(double kappa, double length, double curved) {
  return RobotModel({makeTube(length, curved, kappa, 1.0e-3, 0.8e-3)}, {}, "one");
}

RobotModel twoTubes(double kappa, double lt) {
  return RobotModel({makeTube(0.1 + lt, 0.1, kappa, 1.0e-3, 0.8e-3),
                     makeTube(0.1 + lt, 0.1, kappa, 1.4e-3, 1.2e-3)},
                    {}, "two");
}

RobotModel twoTubesWithoutTransmission(double kappa, double length) {
  return RobotModel(
      {makeTube(length, 0.1, kappa, 1.0e-3, 0.8e-3), makeTube(length, 0.1, kappa, 1.4e-3, 1.2e-3)},
      {}, "two-none", Transmission::kNone);
}

RobotModel threeTubes() {
  return RobotModel(
      {makeTube(0.25, 0.10, 10, 1.111e-3, 0.86e-3), makeTube(0.175, 0.075, 10, 1.4789e-3, 1.21e-3),
       makeTube(0.10, 0.05, 10, 1.8398e-3, 1.5789e-3)},
      {}, "three");
}

RobotModel paperRobot(Transmission transmission) {
  // Relative bending stiffness 0.05 / 1 / 5 / 5 (SPEC 1.1), GJ = k / (1 + nu).
  auto tube = [](double length, double curved, double kappa, double k, double od, double id) {
    TubeParams t;
    t.length = length;
    t.curved_length = curved;
    t.kappa = kappa;
    t.bending_stiffness = k;
    t.torsional_stiffness = k / (1 + kNu);
    t.outer_radius = od / 2;
    t.inner_radius = id / 2;
    return t;
  };
  // The lengths of config/robots/paper-table2.yaml (coded here so these tests do not depend on
  // the YAML loader, which tests/config checks against the same numbers).
  std::vector<TubeParams> tubes = {tube(0.27582, 0.01265, 0.0, 0.05, 0.8e-3, 0.5e-3),
                                   tube(0.25317, 0.06670, 52.63, 1.0, 1.4e-3, 1.0e-3),
                                   tube(0.17647, 0.06647, 52.2, 5.0, 2.0e-3, 1.6e-3),
                                   tube(0.16647, 0.06647, 52.2, 5.0, 2.5e-3, 2.1e-3)};
  std::vector<SectionParams> sections(3);
  sections[0] = {SectionKind::kZeroCurvature, 0, 1, 0.01265};
  sections[1] = {SectionKind::kFixedCurvature, 1, 1, 0.06670};
  sections[2] = {SectionKind::kVariableCurvature, 2, 2, 0.06647};
  return RobotModel(tubes, sections, "paper-table2", transmission);
}

std::uint32_t testSeed(std::uint32_t fallback) {
  return static_cast<std::uint32_t>(test_support::envSeed(fallback));
}

UniformSample uniformSample(const RobotModel& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  UniformSample s;
  s.phi.resize(m.numSections());
  s.tip.resize(m.numTubes());
  for (int k = 0; k < m.numSections(); ++k) s.phi[k] = u(rng) * m.section(k).phi_max;
  for (int i = 0; i < m.numTubes(); ++i) s.tip[i] = 2 * core::kPi * (u(rng) - 0.5);
  s.s_end = m.tubeEndsFromPhi(s.phi);
  return s;
}

}  // namespace ctr::kinematics::test
