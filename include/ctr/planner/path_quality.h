#pragma once
// Measures of a guidance curve (issue 20): its length and its self-approach, the smallest
// distance between two of its samples that lie more than a given arc length apart along it
// (a loop or a knot makes it small). Pure functions of the samples, no allocation beyond the
// arc-length table.

#include <vector>

#include <Eigen/Core>

namespace ctr::planner {

/// Polyline length of the points [m].
double polylineLength(const std::vector<Eigen::Vector3d>& points);

/// Smallest |p_i - p_j| over the sample pairs whose arc length along the polyline between them
/// is more than min_arc [m]; +infinity when no pair is that far apart (a curve shorter than
/// min_arc). Exact: pairs are skipped only where the 1-Lipschitz bound
/// |p_i - p_k| >= |p_i - p_j| - arc(j, k) proves they cannot beat the best so far.
double selfApproach(const std::vector<Eigen::Vector3d>& points, double min_arc);

}  // namespace ctr::planner
