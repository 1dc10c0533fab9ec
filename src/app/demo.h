#pragma once
// Parts of `ctrguide demo` (the quick start's main job). App-only.

#include <string>

namespace ctr::app {

/// The kinematics part: representative configurations of the robot (empty path: the embedded
/// default) into out/demo_shapes.csv and out/demo_summary.json, a table on stdout. Returns
/// the number of configurations that found no equilibrium. UsageError for a bad robot or out.
int runKinematicsDemo(const std::string& robot, const std::string& out);

}  // namespace ctr::app
