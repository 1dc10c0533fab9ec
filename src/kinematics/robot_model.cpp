#include "ctr/kinematics/robot_model.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "ctr/core/fnv1a.h"
#include "ctr/core/limits.h"
#include "ctr/core/units.h"

namespace ctr::kinematics {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

bool finitePositive(double v) { return std::isfinite(v) && v > 0; }

}  // namespace

double bendingStiffness(double youngs_modulus, double outer_radius, double inner_radius) {
  const double r4o = std::pow(outer_radius, 4), r4i = std::pow(inner_radius, 4);
  return youngs_modulus * core::kPi / 4.0 * (r4o - r4i);
}

RobotModel::RobotModel(std::vector<TubeParams> tubes, std::vector<SectionParams> sections,
                       std::string name, Transmission transmission)
    : name_(std::move(name)),
      transmission_(transmission),
      tubes_(std::move(tubes)),
      sections_(std::move(sections)) {
  if (tubes_.empty()) fail("robot has no tubes");
  if (tubes_.size() > static_cast<std::size_t>(core::kMaxTubes)) {
    fail("robot has more than " + std::to_string(core::kMaxTubes) +
         " tubes (core::kMaxTubes: the capacity of every module's fixed-size records)");
  }
  for (std::size_t i = 0; i < tubes_.size(); ++i) {
    const TubeParams& t = tubes_[i];
    const std::string who = "tube " + std::to_string(i) + " (" + t.name + ")";
    if (!finitePositive(t.length)) fail(who + ": length must be a finite positive number");
    if (!std::isfinite(t.curved_length) || t.curved_length < 0 || t.curved_length > t.length)
      fail(who + ": curved length must lie in [0, length]");
    if (!std::isfinite(t.kappa)) fail(who + ": curvature must be finite");
    if (!finitePositive(t.bending_stiffness)) fail(who + ": bending stiffness must be > 0");
    if (!finitePositive(t.torsional_stiffness)) fail(who + ": torsional stiffness must be > 0");
    if (!finitePositive(t.outer_radius)) fail(who + ": outer radius must be > 0");
    if (!std::isfinite(t.inner_radius) || t.inner_radius < 0 || t.inner_radius >= t.outer_radius)
      fail(who + ": inner radius must lie in [0, outer radius)");
    if (i > 0 && tubes_[i - 1].outer_radius > t.inner_radius + 1e-12)
      fail(who + ": its inner radius is smaller than the outer radius of tube " +
           std::to_string(i - 1) + " which must fit inside it");
  }
  if (sections_.empty()) {
    // Plain tubes: every tube is its own section.
    for (std::size_t i = 0; i < tubes_.size(); ++i) {
      SectionParams s;
      s.kind = tubes_[i].kappa != 0 ? SectionKind::kFixedCurvature : SectionKind::kZeroCurvature;
      s.first_tube = static_cast<int>(i);
      s.num_tubes = 1;
      s.phi_max = tubes_[i].length;
      sections_.push_back(s);
    }
  }
  section_of_tube_.assign(tubes_.size(), -1);
  int next = 0;
  for (std::size_t k = 0; k < sections_.size(); ++k) {
    const SectionParams& s = sections_[k];
    const std::string who = "section " + std::to_string(k);
    if (s.first_tube != next)
      fail(who + ": sections must cover the tubes in order, innermost first");
    const int want = s.kind == SectionKind::kVariableCurvature ? 2 : 1;
    if (s.num_tubes != want)
      fail(who + ": a " + std::string(want == 2 ? "variable" : "fixed/zero") +
           "-curvature section has " + std::to_string(want) + " tube(s)");
    if (s.first_tube + s.num_tubes > numTubes()) fail(who + ": refers to missing tubes");
    if (!std::isfinite(s.phi_max) || s.phi_max < 0) fail(who + ": phi_max must be >= 0");
    for (int j = 0; j < s.num_tubes; ++j) section_of_tube_[s.first_tube + j] = static_cast<int>(k);
    if (s.kind == SectionKind::kZeroCurvature && tubes_[s.first_tube].kappa != 0)
      fail(who + ": a zero-curvature section's tube must be straight");
    next += s.num_tubes;
  }
  if (next != numTubes()) fail("sections do not cover every tube");

  // Largest reach: every section fully extended.
  Eigen::VectorXd phi(numSections());
  for (int k = 0; k < numSections(); ++k) phi[k] = sections_[k].phi_max;
  max_reach_ = tubeEndsFromPhi(phi).maxCoeff();
  for (const TubeParams& t : tubes_) max_reach_ = std::max(max_reach_, t.length);

  for (int i = 0; i + 1 < numTubes(); ++i) {
    if (tubes_[i].kappa != 0 && tubes_[i + 1].kappa != 0 && tubes_[i].curved_length > 0 &&
        tubes_[i + 1].curved_length > 0)
      curved_pairs_.push_back(i);
  }
}

void RobotModel::tubeEndsFromPhi(const double* phi, double* s_end) const {
  // A section's distal end stands phi beyond the next outer section's distal end, the outermost
  // (last) section's beyond the base plane. Both tubes of a VC section end together.
  double base = 0;  // distal end of the next outer section
  for (int k = numSections() - 1; k >= 0; --k) {
    const double end = base + phi[k];
    for (int j = 0; j < sections_[k].num_tubes; ++j) s_end[sections_[k].first_tube + j] = end;
    base = end;
  }
}

Eigen::VectorXd RobotModel::tubeEndsFromPhi(const Eigen::Ref<const Eigen::VectorXd>& phi) const {
  Eigen::VectorXd s_end(numTubes());
  tubeEndsFromPhi(phi.data(), s_end.data());
  return s_end;
}

Eigen::VectorXd RobotModel::tubeEndsFromBeta(const Eigen::Ref<const Eigen::VectorXd>& beta) const {
  Eigen::VectorXd s_end(numTubes());
  for (int i = 0; i < numTubes(); ++i) s_end[i] = beta[i] + tubes_[i].length;
  return s_end;
}

Eigen::VectorXd RobotModel::phiFromTubeEnds(const Eigen::Ref<const Eigen::VectorXd>& s_end) const {
  Eigen::VectorXd phi(numSections());
  for (int k = 0; k < numSections(); ++k) {
    const double end = s_end[sections_[k].first_tube];
    const double outer = k + 1 < numSections() ? s_end[sections_[k + 1].first_tube] : 0.0;
    phi[k] = end - outer;
  }
  return phi;
}

std::string RobotModel::checkTubeEnds(const Eigen::Ref<const Eigen::VectorXd>& s_end) const {
  constexpr double kTol = 1e-9;
  if (s_end.size() != numTubes())
    return "expected " + std::to_string(numTubes()) + " tube positions, got " +
           std::to_string(s_end.size());
  for (int i = 0; i < numTubes(); ++i) {
    std::ostringstream os;
    if (!std::isfinite(s_end[i])) return "tube " + std::to_string(i) + ": position is not finite";
    if (s_end[i] < -kTol) {
      os << "tube " << i << " ends " << -s_end[i] * 1e3 << " mm behind the base plane";
      return os.str();
    }
    if (s_end[i] - tubes_[i].length > kTol) {
      os << "tube " << i << ": its clamp would be " << (s_end[i] - tubes_[i].length) * 1e3
         << " mm beyond the base plane (the tube is only " << tubes_[i].length * 1e3 << " mm long)";
      return os.str();
    }
    if (i + 1 < numTubes() && s_end[i] < s_end[i + 1] - kTol) {
      os << "tube " << i << " ends inside tube " << i + 1 << " (" << s_end[i] * 1e3 << " mm < "
         << s_end[i + 1] * 1e3 << " mm)";
      return os.str();
    }
  }
  for (const SectionParams& s : sections_) {
    if (s.num_tubes == 2 && std::abs(s_end[s.first_tube] - s_end[s.first_tube + 1]) > kTol)
      return "tubes " + std::to_string(s.first_tube) + " and " + std::to_string(s.first_tube + 1) +
             " form a variable-curvature section and must end together";
  }
  return {};
}

std::string RobotModel::checkPhi(const Eigen::Ref<const Eigen::VectorXd>& phi) const {
  if (phi.size() != numSections())
    return "expected " + std::to_string(numSections()) + " section extensions, got " +
           std::to_string(phi.size());
  for (int k = 0; k < numSections(); ++k) {
    if (!std::isfinite(phi[k]) || phi[k] < -1e-12 || phi[k] > sections_[k].phi_max + 1e-12) {
      std::ostringstream os;
      os << "section " << k << ": extension " << phi[k] * 1e3 << " mm outside [0, "
         << sections_[k].phi_max * 1e3 << "] mm";
      return os.str();
    }
  }
  return {};
}

std::uint64_t RobotModel::hash() const {
  core::Fnv1a64 h(core::kContentHashOffset);
  for (const TubeParams& t : tubes_) {
    const double v[] = {
        t.length,       t.curved_length, t.kappa, t.bending_stiffness, t.torsional_stiffness,
        t.outer_radius, t.inner_radius};
    h.bytes(v, sizeof(v));
  }
  for (const SectionParams& s : sections_) {
    const int iv[] = {static_cast<int>(s.kind), s.first_tube, s.num_tubes};
    h.bytes(iv, sizeof(iv));
    h.f64(s.phi_max);
  }
  if (transmission_ == Transmission::kNone) {
    const char tag[] = "transmission:none";
    h.bytes(tag, sizeof(tag) - 1);
  }
  return h.digest();
}

}  // namespace ctr::kinematics
