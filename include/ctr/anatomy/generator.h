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
};
/// "normal" or "hydrocephalus"; throws std::invalid_argument otherwise.
VentriclePreset parseVentriclePreset(const std::string& text);
const char* presetName(VentriclePreset preset);

struct GeneratorOptions {
  VentriclePreset preset = VentriclePreset::kHydrocephalus;
  double voxel_size = 1e-3;  ///< meshing resolution [m]
  bool both_sides = true;    ///< left and right ventricles (else the right one only)
  /// Hydrocephalus only: how far beyond the preset the ventricles are dilated. Every
  /// cross-section's half-axes grow by this factor (1: the preset; the shipped default scene's
  /// value and why: config/scenes/README.md). Range 0.5..3.
  double enlargement = 1.0;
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
