#pragma once
// Small meshes and helpers for the anatomy tests.

#include <cstdint>
#include <cstdlib>
#include <string>

#include "../support/test_seed.h"
#include "ctr/anatomy/anatomy.h"

namespace ctr::anatomy::test {

/// Seed for random tests: CTR_TEST_SEED overrides the default; printed by the caller.
inline std::uint32_t testSeed(std::uint32_t fallback) {
  return static_cast<std::uint32_t>(test_support::envSeed(fallback));
}

/// Icosphere of the given radius [m] and subdivision level, outward, closed.
TriangleMesh icosphere(double radius, int level,
                       const Eigen::Vector3d& centre = Eigen::Vector3d::Zero());
/// Axis-aligned cube [0, side]^3, 12 triangles, outward.
TriangleMesh cube(double side);
/// A fresh temporary directory for this test binary.
std::string tempDir();
/// Exact point-to-triangle-mesh distance, brute force (independent of the anatomy code).
double bruteDistance(const TriangleMesh& mesh, const Eigen::Vector3d& p);
/// Inside by ray parity along a fixed irrational direction, brute force over all triangles.
bool bruteInside(const TriangleMesh& mesh, const Eigen::Vector3d& p);

}  // namespace ctr::anatomy::test
