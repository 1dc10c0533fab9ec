#pragma once
// Criteria (8) and weight (9) between two arbitrary configurations (a vertex and the current
// configuration, or two vertices that need not be neighbours), with centre lines in double
// precision. Same definitions as the roadmap's local planner (src/roadmap/local_planner.cpp):
// f_ee = tip distance, |dphi| per section, |wrap(dalpha^B)| per tube, h_cl = RMS distance of
// the centre lines walked in step (the shorter repeating its tip);
// w = f_ee + w_phi sum|dphi| + w_alpha[1/deg] sum|dalpha^B|[deg] + w_cl h_cl.

#include <vector>

#include <Eigen/Core>

#include "ctr/roadmap/types.h"

namespace ctr::planner {

/// One configuration as the criteria see it (pointers into caller storage, one frame).
struct ConfigView {
  const double* phi = nullptr;         ///< num_sections [m]
  const double* alpha_base = nullptr;  ///< num_tubes [rad]
  const double* tip = nullptr;         ///< 3 [m]
  /// Centre line resampled every eps_Arc,FK from the base plane (null: h_cl unknown).
  const std::vector<Eigen::Vector3d>* centreline = nullptr;
};

/// The terms of (8)/(9) for a pair.
struct PairTerms {
  double f_ee = 0;       ///< tip distance [m]
  double sum_phi = 0;    ///< sum |dphi| [m]
  double sum_alpha = 0;  ///< sum |wrap(dalpha^B)| [rad]
  double max_phi = 0;    ///< largest |dphi| [m]
  double max_alpha = 0;  ///< largest |wrap(dalpha^B)| [rad]
  double h_cl = 0;       ///< [m], 0 when a centre line is missing
  bool has_cl = false;   ///< both centre lines given
  /// (9) without the h_cl term.
  double lowerWeight(const roadmap::EdgeParams& p) const;
  /// (9) (with w_cl h_cl when has_cl).
  double weight(const roadmap::EdgeParams& p) const;
  /// (8): eps_min <= f_ee <= eps_max (eps_min ignored when `ignore_eps_min`), every window
  /// strictly below its limit, h_cl < eps_cl (when has_cl).
  bool meets8(const roadmap::EdgeParams& p, bool ignore_eps_min = false) const;
};

/// h_cl of two centre lines (RMS over max(n_a, n_b) points, the shorter repeating its tip).
double centrelineRms(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

/// Terms without h_cl (cheap), then `addCentrelines` to add it.
PairTerms pairTerms(const roadmap::Dims& dims, const ConfigView& a, const ConfigView& b);
void addCentrelines(PairTerms& terms, const ConfigView& a, const ConfigView& b);

}  // namespace ctr::planner
