#pragma once
// Measures of a guidance curve (issue 20): its length and its self-approach, the smallest
// distance between two of its samples that lie more than a given arc length apart along it
// (a loop or a knot makes it small). Pure functions of the samples, no allocation beyond the
// arc-length table.

#include <cstddef>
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

/// A loop of a polyline: samples `first` < `last` closer than a gap with more arc between them
/// than min_arc; both are points.size() when there is none.
struct LoopPair {
  std::size_t first, last;
};

/// The widest loop (the pair with the most arc length between them; ties: the smaller first,
/// then the larger last) among the pairs closer than max_gap [m] with more than min_arc [m] of
/// arc between them. `arc` is the cumulative arc length of `points` (arc[0] = 0); a start with
/// skip_first[i] != 0 is not considered (null: none skipped). Exact: a candidate is skipped only
/// where |p_k - p_first| >= |p_j - p_first| - |arc_k - arc_j| proves it is not within the gap.
LoopPair widestLoop(const std::vector<Eigen::Vector3d>& points, const std::vector<double>& arc,
                    double min_arc, double max_gap, const std::vector<char>* skip_first);

}  // namespace ctr::planner
