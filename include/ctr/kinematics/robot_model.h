#pragma once
// Immutable description of a concentric tube robot: tubes and the sections that translate them.
// SI units throughout (m, rad, N m^2). Tube 0 is the innermost. Shared read-only between threads.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ctr::kinematics {

/// One super-elastic tube: a straight proximal part followed by a planar precurved distal part.
struct TubeParams {
  std::string name;
  double length = 0;               ///< total length from actuator clamp to distal end [m]
  double curved_length = 0;        ///< length of the precurved distal part [m]
  double kappa = 0;                ///< precurvature of the curved part [1/m] (u* = kappa e_x)
  double bending_stiffness = 0;    ///< k = E I [N m^2] (only ratios matter without load)
  double torsional_stiffness = 0;  ///< GJ [N m^2]
  double outer_radius = 0;         ///< outer radius, for collision [m]
  double inner_radius = 0;         ///< inner radius [m]
};

/// What translates as one joint (Dupont 2010).
enum class SectionKind {
  kVariableCurvature,  ///< two tubes translating together, rotating independently (3 DoF)
  kFixedCurvature,     ///< one curved tube (2 DoF)
  kZeroCurvature,      ///< one straight tube (2 DoF)
};

/// A section: tubes [first_tube, first_tube + num_tubes), extension phi in [0, phi_max].
/// phi is how far the section's distal end stands beyond the distal end of the next outer
/// section (the outermost section: beyond the base plane).
struct SectionParams {
  SectionKind kind = SectionKind::kFixedCurvature;
  int first_tube = 0;
  int num_tubes = 1;
  double phi_max = 0;  ///< [m]
};

/// How a tube's base angle alpha^B reaches it (SPEC 1.2 base condition,
/// alpha^B = psi(0) - L_t psi'(0)).
enum class Transmission {
  /// A straight transmission from the actuator clamp to the base plane, L_t = length - s_end:
  /// it twists under the tube's torque and shortens as the tube is pushed forward.
  kPhysical,
  /// The authors' convention (RAM2017-CTR-kinematics): alpha^B acts at the base plane, L_t = 0.
  kNone,
};

/// Robot model. Construction validates and throws std::invalid_argument with a reason.
/// Joint vector q = [phi (numSections), alpha (numTubes)], innermost first.
class RobotModel {
 public:
  RobotModel(std::vector<TubeParams> tubes, std::vector<SectionParams> sections,
             std::string name = "robot", Transmission transmission = Transmission::kPhysical);

  const std::string& name() const { return name_; }
  int numTubes() const { return static_cast<int>(tubes_.size()); }
  int numSections() const { return static_cast<int>(sections_.size()); }
  int numJoints() const { return numSections() + numTubes(); }
  const TubeParams& tube(int i) const { return tubes_[i]; }
  const SectionParams& section(int k) const { return sections_[k]; }
  const std::vector<TubeParams>& tubes() const { return tubes_; }
  const std::vector<SectionParams>& sections() const { return sections_; }
  /// Section index of tube i.
  int sectionOfTube(int i) const { return section_of_tube_[i]; }
  Transmission transmission() const { return transmission_; }
  /// Transmission length L_t of tube i whose distal end is at s_end [m]: length - s_end for a
  /// physical transmission, 0 for none.
  template <class T>
  T transmissionLength(int i, const T& s_end) const {
    return transmission_ == Transmission::kPhysical ? T(tubes_[i].length) - s_end : T(0.0);
  }

  /// Distal-end arc-length positions s_end (m, numTubes) from section extensions phi (m).
  /// Convenience form (allocates the result); per-sample code uses the overload below.
  Eigen::VectorXd tubeEndsFromPhi(const Eigen::Ref<const Eigen::VectorXd>& phi) const;
  /// Allocation-free form for hot paths: reads phi[0, numSections), writes
  /// s_end[0, numTubes) into caller-owned storage (per-thread scratch). s_end must not overlap phi.
  void tubeEndsFromPhi(const double* phi, double* s_end) const;
  /// Distal-end positions from the clamp positions beta (m, numTubes): s_end = beta + length.
  Eigen::VectorXd tubeEndsFromBeta(const Eigen::Ref<const Eigen::VectorXd>& beta) const;
  /// Section extensions phi from distal-end positions (inverse of tubeEndsFromPhi; a VC
  /// section takes its first tube's end).
  Eigen::VectorXd phiFromTubeEnds(const Eigen::Ref<const Eigen::VectorXd>& s_end) const;

  /// Empty string if s_end is a physically valid placement (every tube end at or beyond the
  /// base plane, every clamp at or behind it, inner tubes at least as far out as outer ones,
  /// tubes of a VC section ending together), else a one-line reason.
  std::string checkTubeEnds(const Eigen::Ref<const Eigen::VectorXd>& s_end) const;
  /// Empty string if phi lies within [0, phi_max] for every section, else a reason.
  std::string checkPhi(const Eigen::Ref<const Eigen::VectorXd>& phi) const;

  /// Largest distal-end position any configuration reaches [m] (sizes shape buffers).
  double maxReach() const { return max_reach_; }
  /// Neighbouring tube pairs (i, i+1) that both have curved parts: the pairs the stability
  /// measure examines.
  const std::vector<int>& curvedPairs() const { return curved_pairs_; }
  /// Content hash of the model (robot identity in roadmap files). A physical transmission
  /// hashes as before the choice existed, so that existing roadmaps keep their identity.
  std::uint64_t hash() const;

 private:
  std::string name_;
  Transmission transmission_ = Transmission::kPhysical;
  std::vector<TubeParams> tubes_;
  std::vector<SectionParams> sections_;
  std::vector<int> section_of_tube_;
  std::vector<int> curved_pairs_;
  double max_reach_ = 0;
};

/// Relative bending-stiffness convenience: E I for a tube of outer/inner radius (m), E (Pa).
double bendingStiffness(double youngs_modulus, double outer_radius, double inner_radius);

}  // namespace ctr::kinematics
