#pragma once
// The shortest route of a point (the robot's tip) through an anatomy's free space, kept a
// clearance from every wall: the reference a guidance path is measured against (issue 20,
// `tip_route_mm`). A 26-neighbour A* over a lazily labelled grid (a node is free when the
// anatomy's signed distance there is >= the clearance), then string pulling by line of sight so
// the route is not held to the grid's 26 directions. docs/planner.md says how close it is to the
// true geodesic and in which direction it errs.
//
// One TipRouter per scene (it caches the grid labels between queries); route() is const and
// thread safe (queries are serialised by a mutex; the scratch is the router's own).

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "ctr/anatomy/anatomy.h"

namespace ctr::anatomy {

struct TipRouteOptions {
  double clearance = 1e-3;    ///< required signed distance from the walls [m] (d_col^thres + r_tip)
  double grid_step = 0.5e-3;  ///< grid spacing [m] (<= 0.5 mm for issue 20)
  /// String pulling (line of sight) after the grid search; false: the plain 26-neighbour grid
  /// length (for tests against a brute-force Dijkstra).
  bool any_angle = true;
  /// Free tests along a line-of-sight segment every this fraction of grid_step.
  double segment_check_fraction = 0.25;
};

enum class TipRouteStatus {
  kFound,       ///< a route exists
  kEndBlocked,  ///< an end has no free grid node within two steps
  kNoRoute,     ///< the ends lie in different free regions
};
const char* toString(TipRouteStatus status);

struct TipRoute {
  TipRouteStatus status = TipRouteStatus::kNoRoute;
  double length = 0;                      ///< route length [m] (0 unless found)
  bool straight = false;                  ///< the straight segment is free (length = |b - a|)
  std::vector<Eigen::Vector3d> points_W;  ///< the route's polyline, world frame [m], a ... b
  std::size_t expanded = 0;               ///< grid nodes A* closed
};

/// Shortest-route engine over one anatomy (world frame).
class TipRouter {
 public:
  /// The grid covers the anatomy's bounds plus two steps. Throws std::invalid_argument for a
  /// non-positive step or clearance below zero, or a grid above 2^31 nodes.
  TipRouter(std::shared_ptr<const Anatomy> anatomy, const TipRouteOptions& options);
  ~TipRouter();
  TipRouter(const TipRouter&) = delete;
  TipRouter& operator=(const TipRouter&) = delete;

  /// The shortest free route from p_WA to p_WB (world [m]).
  TipRoute route(const Eigen::Vector3d& p_WA, const Eigen::Vector3d& p_WB) const;
  /// Whether p_W is free (signed distance >= clearance).
  bool isFree(const Eigen::Vector3d& p_W) const;
  /// Whether the segment a-b is free at every check (step segment_check_fraction * grid_step).
  bool segmentFree(const Eigen::Vector3d& p_WA, const Eigen::Vector3d& p_WB) const;
  const TipRouteOptions& options() const { return options_; }
  /// Grid nodes per axis.
  Eigen::Vector3i gridSize() const;
  /// Grid node (i, j, k) in world [m].
  Eigen::Vector3d nodePoint(int i, int j, int k) const;

 private:
  struct Impl;
  std::shared_ptr<const Anatomy> anatomy_;
  TipRouteOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctr::anatomy
