#pragma once
// Robots of SPEC 1.5 and the paper's Table II, built in code (independent of the YAML loader).
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <random>

#include <Eigen/Core>

#include "ctr/kinematics/robot_model.h"

namespace ctr::kinematics::test {

constexpr double kE = 50e9;  // Pa
constexpr double kNu = 0.33;

TubeParams makeTube(double length, double curved, double kappa, double od, double id);
/// SPEC 1.5 A: one tube, curved over `curved` of `length`.
RobotModel oneTube(double kappa, double length, double curved);
/// SPEC 1.5 B: two tubes of equal kappa, curved length 0.1 m, transmission lt.
RobotModel twoTubes(double kappa, double lt);
/// SPEC 1.5 B's tubes, each `length` long (a straight part behind the curved 0.1 m), in the
/// authors' convention: no transmission, the base angles act at the base plane.
RobotModel twoTubesWithoutTransmission(double kappa, double length);
/// SPEC 1.5 D: three tubes.
RobotModel threeTubes();
/// The paper's Table II robot (SPEC 1.1) with the project's chosen lengths and radii; physical
/// transmissions (config/robots/paper-table2-transmission.yaml) unless told otherwise
/// (paper-table2.yaml: none).
RobotModel paperRobot(Transmission transmission = Transmission::kPhysical);

/// Seed for random tests: CTR_TEST_SEED overrides the default; printed by the caller.
std::uint32_t testSeed(std::uint32_t fallback);

/// A configuration of m drawn uniformly: phi_k in [0, phi_max,k], then tip angles alpha^T_i in
/// [-pi, pi), one rng draw each in that order (seeds keep the samples the tests always drew).
struct UniformSample {
  Eigen::VectorXd phi, tip, s_end;
};
UniformSample uniformSample(const RobotModel& m, std::mt19937& rng);

}  // namespace ctr::kinematics::test
