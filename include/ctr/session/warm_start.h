#pragma once
// The guidance warm start (paper IV-B): the joint values of the path sample nearest the robot's
// tip. One cursor per guided deterministic IK (DeterministicIk::stepGuided; the SessionEngine
// and followRoute each own one): the tip advances along the path, so the search runs forward
// from the last sample found and never goes back (a path that passes near itself would
// otherwise pull the robot back to its start).
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace ctr::session {

class WarmStartCursor {
 public:
  /// Forgets the position (a new path).
  void reset() { index_ = 0; }
  /// The sample of p_W nearest `tip` at or after the last one found (p_W must not be empty).
  std::size_t advance(const std::vector<Eigen::Vector3d>& p_W, const Eigen::Vector3d& tip) {
    double best = (p_W[index_] - tip).squaredNorm();
    for (std::size_t i = index_ + 1; i < p_W.size(); ++i) {
      const double d = (p_W[i] - tip).squaredNorm();
      if (d < best) best = d, index_ = i;
    }
    return index_;
  }
  std::size_t index() const { return index_; }

 private:
  std::size_t index_ = 0;
};

}  // namespace ctr::session
