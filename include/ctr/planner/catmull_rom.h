#pragma once
// Catmull-Rom splines through a sequence of points (SPEC 4): the parameterised family of
// Yuksel, Schaefer and Keyser (2011), knots t_{i+1} = t_i + |P_{i+1} - P_i|^alpha; alpha = 0.5
// (centripetal) never forms cusps or self-intersections within a segment, alpha = 0 (uniform)
// can. The curve passes through every point; end tangents come from reflected phantom points.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace ctr::planner {

/// A point on the spline: position, the segment it lies on (between points segment and
/// segment + 1 of the de-duplicated input) and the local parameter u in [0, 1].
struct SplinePoint {
  Eigen::Vector3d p;
  int segment = 0;
  double u = 0;
};

/// Point at u in [0, 1] of the segment P1 -> P2 with neighbours P0, P3 (Barry-Goldman
/// pyramid). P0..P3 must be pairwise distinct where consecutive.
Eigen::Vector3d catmullRomPoint(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, double alpha,
                                double u);

/// Removes consecutive points closer than `tolerance` [m]; `kept` (optional) gets the index in
/// `points` of each kept point.
std::vector<Eigen::Vector3d> dedupe(const std::vector<Eigen::Vector3d>& points, double tolerance,
                                    std::vector<int>* kept = nullptr);

/// Samples the spline through `points` (consecutive duplicates removed first, `kept` as in
/// dedupe) every `step` of arc length (approximately: the arc length of a dense polyline of
/// the curve, `subdivisions` per segment), first and last samples exactly the end points.
/// One point: one sample. Alpha 0.5: centripetal.
std::vector<SplinePoint> sampleCatmullRom(const std::vector<Eigen::Vector3d>& points, double step,
                                          double alpha = 0.5, std::vector<int>* kept = nullptr,
                                          int subdivisions = 64);

}  // namespace ctr::planner
