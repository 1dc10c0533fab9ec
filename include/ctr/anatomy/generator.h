#pragma once
// Deterministic procedural lateral ventricles (SPEC 2): centripetal-free uniform Catmull-Rom
// centre lines of frontal horn, body, atrium, occipital and temporal horns with per-point
// elliptical cross-sections; the implicit union of ellipsoids swept along them, cut by a
// septum plane, meshed with OpenVDB's volume-to-mesh. Frame: patient RAS (x left to right,
// y posterior to anterior, z inferior to superior), metres, origin between the foramina.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/anatomy/anatomy.h"

namespace ctr::anatomy {

/// Which ventricles.
enum class VentriclePreset {
  kNormal,         ///< healthy adult: about 105 mm front to back, ~9 mL per side
  kHydrocephalus,  ///< enlarged: ~45-50 mL per side, flattened against the septum
  /// ballooned: heights grow ~3x as much as widths; at enlargement 1.5 with a fenestrated
  /// septum ~298 mL, 91 x 131 x 72 mm (the embedded default scene)
  kSevereHydrocephalus,
};
/// "normal", "hydrocephalus" or "severe-hydrocephalus"; throws std::invalid_argument otherwise.
VentriclePreset parseVentriclePreset(const std::string& text);
const char* presetName(VentriclePreset preset);

/// The septum pellucidum between the two lateral ventricles.
enum class Septum {
  kIntact,       ///< a plane |x| < septum half-thickness: two separate ventricles
  kFenestrated,  ///< with a window in the front of the body: one cavity, two lobes joined by a
                 ///< narrowing (as in severe, long-standing hydrocephalus; docs/anatomy.md)
};
/// "intact" or "fenestrated"; throws std::invalid_argument otherwise.
Septum parseSeptum(const std::string& text);
const char* septumName(Septum septum);

struct GeneratorOptions {
  VentriclePreset preset = VentriclePreset::kHydrocephalus;
  double voxel_size = 1e-3;  ///< meshing resolution [m]
  bool both_sides = true;    ///< left and right ventricles (else the right one only)
  /// Hydrocephalus presets only: how far beyond the preset the ventricles are dilated. Every
  /// cross-section's half-axes grow by this factor (1: the preset; the shipped default scene's
  /// value and why: config/scenes/README.md). Range 0.5..3.
  double enlargement = 1.0;
  /// Fenestrated: the window is an ellipsoid centred on the midline, in front of the body's
  /// widest section, reaching each side's centre line; it scales with the enlargement
  /// (docs/anatomy.md gives its size). Needs both sides.
  Septum septum = Septum::kIntact;
};

/// Landmarks of the right lateral ventricle, world frame [m].
struct VentricleLandmarks {
  Eigen::Vector3d entry_W = Eigen::Vector3d::Zero();       ///< base point in the frontal horn
  Eigen::Vector3d entry_dir_W = Eigen::Vector3d::UnitZ();  ///< unit, posteriorly along the body
  std::vector<Eigen::Vector3d> floor_targets_W;  ///< 13 along the floor of body and atrium
};

struct GeneratedVentricles {
  TriangleMesh mesh;  ///< closed, outward, metres
  VentricleLandmarks landmarks;
};

/// Generates the ventricles; the same options give the same mesh bit for bit.
GeneratedVentricles generateVentricles(const GeneratorOptions& options = {});

}  // namespace ctr::anatomy
