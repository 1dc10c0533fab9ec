// Procedural lateral ventricles: implicit union of ellipsoids swept along Catmull-Rom centre
// lines, meshed by OpenVDB's tools::volumeToMesh (a maintained, watertight mesher: no
// hand-written marching cubes). OpenVDB headers stay in this file (slow to compile).

#include <openvdb/openvdb.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ctr/anatomy/generator.h"

namespace ctr::anatomy {

namespace {

// A control point of a centre line, millimetres: position, half-width (horizontal, across
// the tangent) and half-height.
struct Ctrl {
  double x, y, z, a, b;
};

struct Sample {
  Eigen::Vector3d c;        // mm
  Eigen::Vector3d t, w, u;  // tangent, width axis, height axis
  double a, b;
};

using Vec5 = Eigen::Matrix<double, 5, 1>;

Vec5 toVec(const Ctrl& c) { return (Vec5() << c.x, c.y, c.z, c.a, c.b).finished(); }

// Uniform Catmull-Rom through the control points (end points repeated), resampled every
// `step` mm of arc length.
std::vector<Sample> sweep(const std::vector<Ctrl>& ctrl, double step) {
  std::vector<Vec5> dense;
  const int n = static_cast<int>(ctrl.size());
  for (int i = 0; i + 1 < n; ++i) {
    const Vec5 p0 = toVec(ctrl[static_cast<std::size_t>(std::max(i - 1, 0))]);
    const Vec5 p1 = toVec(ctrl[static_cast<std::size_t>(i)]);
    const Vec5 p2 = toVec(ctrl[static_cast<std::size_t>(i + 1)]);
    const Vec5 p3 = toVec(ctrl[static_cast<std::size_t>(std::min(i + 2, n - 1))]);
    for (int k = 0; k < 64; ++k) {
      const double s = k / 64.0, s2 = s * s, s3 = s2 * s;
      dense.push_back(0.5 * ((2 * p1) + (-p0 + p2) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s2 +
                             (-p0 + 3 * p1 - 3 * p2 + p3) * s3));
    }
  }
  dense.push_back(toVec(ctrl.back()));
  std::vector<Sample> out;
  double carried = 0;
  for (std::size_t i = 0; i + 1 < dense.size(); ++i) {
    const Eigen::Vector3d p = dense[i].head<3>(), q = dense[i + 1].head<3>();
    const double len = (q - p).norm();
    if (len <= 0) continue;
    while (carried <= len) {
      const double f = carried / len;
      const Vec5 v = dense[i] + f * (dense[i + 1] - dense[i]);
      Sample s;
      s.c = v.head<3>();
      s.t = (q - p) / len;
      Eigen::Vector3d w = s.t.cross(Eigen::Vector3d::UnitZ());
      if (w.norm() < 1e-6) w = Eigen::Vector3d::UnitX();
      s.w = w.normalized();
      s.u = s.w.cross(s.t);
      s.a = v[3];
      s.b = v[4];
      out.push_back(s);
      carried += step;
    }
    carried -= len;
  }
  return out;
}

struct Shape {
  std::vector<Ctrl> main;      // frontal horn tip -> body -> atrium -> occipital horn tip
  std::vector<Ctrl> temporal;  // atrium -> temporal horn tip
  double septum_half = 1.5;    // half thickness of the septum [mm]
  // Fenestration (Septum::kFenestrated): an ellipsoid on the midline [mm].
  Eigen::Vector3d window_c = Eigen::Vector3d::Zero(), window_r = Eigen::Vector3d::Ones();
};

// The hydrocephalus presets' dilation of a centre line: half-widths x ka, half-heights x kb
// (each plus 1.5 mm), then both x enlargement; centre lines kx as far from the midline, dz up.
void grow(std::vector<Ctrl>& v, double enlargement, double ka, double kb, double kx, double dz) {
  for (Ctrl& c : v) {
    c.a = (c.a * ka + 1.5) * enlargement;
    c.b = (c.b * kb + 1.5) * enlargement;
    c.x = c.x * kx;
    c.z += dz;
  }
}

// Right lateral ventricle (x > 0), millimetres, RAS. Normal: after SPL-like proportions
// (105 mm front to back, frontal horn ~25 mm, body ~35 mm, atrium, occipital horn ~25 mm,
// temporal horn curving down and forward ~45 mm).
Shape shapeFor(VentriclePreset preset, double enlargement) {
  Shape s;
  s.main = {{7, 40, 3, 2.5, 3.5},   {9, 32, 9, 4.0, 5.5},   {11, 20, 13, 4.5, 5.0},
            {13, 6, 16, 5.0, 3.5},  {16, -8, 16, 5.5, 3.5}, {20, -20, 12, 6.5, 5.0},
            {23, -30, 6, 7.0, 6.5}, {22, -43, 4, 4.0, 4.0}, {18, -57, 4, 2.0, 2.0}};
  s.temporal = {{23, -30, 6, 7.0, 6.5},
                {28, -25, -5, 4.5, 4.5},
                {30, -14, -14, 3.5, 3.5},
                {28, -2, -19, 3.0, 2.5},
                {26, 7, -21, 2.0, 2.0}};
  if (preset == VentriclePreset::kSevereHydrocephalus) {
    // Ballooned: the bodies and horns grow in height about three times as much as in width
    // (long-standing severe hydrocephalus rounds the ventricles; the authors' ventricles are
    // 91 x 125 x 90 mm, config/scenes/README.md), the centre lines stay closer to the midline.
    grow(s.main, enlargement, 1.2, 3.4, 1.1, 1.0);
    grow(s.temporal, enlargement, 1.6, 1.6, 1.15, 0.0);
    s.septum_half = 1.5;
  } else if (preset == VentriclePreset::kHydrocephalus) {
    // Enlarged: every cross-section grows (height more than width in the body), the
    // centre lines move apart and up; the septum plane flattens the medial walls.
    grow(s.main, enlargement, 1.75, 2.05, 1.3, 1.0);
    grow(s.temporal, enlargement, 1.6, 1.6, 1.15, 0.0);
    s.septum_half = 1.5;
  }
  // The window (Septum::kFenestrated): an ellipsoid centred on the midline, midway (in y and z)
  // between the frontal horn's last and the body's first control point, reaching their mean
  // centre line on either side; 8 mm front to back and 7 mm high per unit of enlargement
  // (half-axes; the normal preset: enlargement 1).
  const double e = preset == VentriclePreset::kNormal ? 1.0 : enlargement;
  const Ctrl& front = s.main[2];
  const Ctrl& body = s.main[3];
  s.window_c = Eigen::Vector3d(0.0, 0.5 * (front.y + body.y), 0.5 * (front.z + body.z));
  s.window_r = Eigen::Vector3d(0.5 * (front.x + body.x), 8.0 * e, 7.0 * e);
  return s;
}

}  // namespace

VentriclePreset parseVentriclePreset(const std::string& text) {
  if (text == "normal") return VentriclePreset::kNormal;
  if (text == "hydrocephalus") return VentriclePreset::kHydrocephalus;
  if (text == "severe-hydrocephalus") return VentriclePreset::kSevereHydrocephalus;
  throw std::invalid_argument("unknown ventricle preset '" + text +
                              "' (expected normal, hydrocephalus or severe-hydrocephalus)");
}

const char* presetName(VentriclePreset preset) {
  switch (preset) {
    case VentriclePreset::kNormal:
      return "normal";
    case VentriclePreset::kHydrocephalus:
      return "hydrocephalus";
    case VentriclePreset::kSevereHydrocephalus:
      return "severe-hydrocephalus";
  }
  return "?";
}

Septum parseSeptum(const std::string& text) {
  if (text == "intact") return Septum::kIntact;
  if (text == "fenestrated") return Septum::kFenestrated;
  throw std::invalid_argument("unknown septum '" + text + "' (expected intact or fenestrated)");
}

const char* septumName(Septum septum) {
  return septum == Septum::kIntact ? "intact" : "fenestrated";
}

GeneratedVentricles generateVentricles(const GeneratorOptions& options) {
  if (!(options.voxel_size >= 1e-4 && options.voxel_size <= 5e-3)) {
    throw std::invalid_argument("generateVentricles: voxel_size must lie in 0.1..5 mm");
  }
  if (!(options.enlargement >= 0.5 && options.enlargement <= 3.0)) {
    throw std::invalid_argument("generateVentricles: enlargement must lie in 0.5..3");
  }
  const bool window = options.septum == Septum::kFenestrated;
  if (window && !options.both_sides) {
    throw std::invalid_argument("generateVentricles: a fenestrated septum needs both sides");
  }
  const Shape shape = shapeFor(options.preset, options.enlargement);
  const double vs = options.voxel_size * 1e3;  // mm
  std::vector<Sample> samples = sweep(shape.main, 0.25 * vs);
  const std::size_t n_main = samples.size();
  {
    std::vector<Sample> t = sweep(shape.temporal, 0.25 * vs);
    samples.insert(samples.end(), t.begin(), t.end());
  }
  // Dense field over the right side's box, then mirrored for the left.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const Sample& s : samples) {
    const double r = std::max(s.a, s.b) + 3 * vs;
    lo = lo.cwiseMin(s.c - Eigen::Vector3d::Constant(r));
    hi = hi.cwiseMax(s.c + Eigen::Vector3d::Constant(r));
  }
  lo.x() = std::max(lo.x(), shape.septum_half - 3 * vs);
  const Eigen::Vector3i i0 = (lo / vs).array().floor().cast<int>();
  const Eigen::Vector3i i1 = (hi / vs).array().ceil().cast<int>();
  const Eigen::Vector3i dim = i1 - i0 + Eigen::Vector3i::Ones();
  const double band = 3 * vs;
  std::vector<float> field(static_cast<std::size_t>(dim.prod()), static_cast<float>(band));
  auto at = [&](int x, int y, int z) -> float& {
    return field[(static_cast<std::size_t>(z) * dim.y() + y) * dim.x() + x];
  };
  for (const Sample& s : samples) {
    const double c_t = std::max(s.a, s.b);  // along the tangent: smooth overlap
    const double r = c_t + 2 * vs;
    const Eigen::Vector3i b0 =
        ((s.c - Eigen::Vector3d::Constant(r)) / vs).array().floor().cast<int>() - i0.array();
    const Eigen::Vector3i b1 =
        ((s.c + Eigen::Vector3d::Constant(r)) / vs).array().ceil().cast<int>() - i0.array();
    const double scale = std::min(s.a, s.b);
    for (int z = std::max(0, b0.z()); z <= std::min(dim.z() - 1, b1.z()); ++z) {
      for (int y = std::max(0, b0.y()); y <= std::min(dim.y() - 1, b1.y()); ++y) {
        for (int x = std::max(0, b0.x()); x <= std::min(dim.x() - 1, b1.x()); ++x) {
          const Eigen::Vector3d p = (Eigen::Vector3d(x, y, z) + i0.cast<double>()) * vs - s.c;
          const double q = std::sqrt(std::pow(p.dot(s.t) / c_t, 2) + std::pow(p.dot(s.w) / s.a, 2) +
                                     std::pow(p.dot(s.u) / s.b, 2));
          const float f = static_cast<float>((q - 1) * scale);
          float& cell = at(x, y, z);
          if (f < cell) cell = f;
        }
      }
    }
  }
  // Septum: intersect with x >= septum_half; a window (an ellipsoid on the midline, mirrored
  // onto itself) is added back as cavity after the cut.
  const double window_scale = shape.window_r.minCoeff();
  for (int z = 0; z < dim.z(); ++z) {
    for (int y = 0; y < dim.y(); ++y) {
      for (int x = 0; x < dim.x(); ++x) {
        const Eigen::Vector3d p = (Eigen::Vector3d(x, y, z) + i0.cast<double>()) * vs;
        float& cell = at(x, y, z);
        cell = std::max(cell, static_cast<float>(shape.septum_half - p.x()));
        if (window) {
          const double q = (p - shape.window_c).cwiseQuotient(shape.window_r).norm();
          cell = std::min(cell, static_cast<float>((q - 1) * window_scale));
        }
        cell = std::clamp(cell, static_cast<float>(-band), static_cast<float>(band));
      }
    }
  }

  openvdb::initialize();
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(static_cast<float>(band));
  grid->setTransform(openvdb::math::Transform::createLinearTransform(vs));
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  {
    // The left side is the right one mirrored; where both sides' boxes overlap (around the
    // septum) the cavity is their union: the smaller value wins.
    auto acc = grid->getAccessor();
    for (int side = 0; side < (options.both_sides ? 2 : 1); ++side) {
      for (int z = 0; z < dim.z(); ++z) {
        for (int y = 0; y < dim.y(); ++y) {
          for (int x = 0; x < dim.x(); ++x) {
            const int gx = side == 0 ? x + i0.x() : -(x + i0.x());
            const openvdb::Coord ijk(gx, y + i0.y(), z + i0.z());
            const float f = std::min(at(x, y, z), acc.getValue(ijk));
            if (f >= band) continue;
            if (f > -band)
              acc.setValueOn(ijk, f);
            else
              acc.setValueOff(ijk, static_cast<float>(-band));
          }
        }
      }
    }
  }
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid, points, tris, quads, 0.0, 0.0);

  GeneratedVentricles out;
  out.mesh.vertices.reserve(points.size());
  for (const openvdb::Vec3s& p : points)
    out.mesh.vertices.emplace_back(1e-3 * p.x(), 1e-3 * p.y(), 1e-3 * p.z());
  for (const openvdb::Vec3I& t : tris) out.mesh.triangles.emplace_back(t.x(), t.y(), t.z());
  const auto& V = out.mesh.vertices;
  for (const openvdb::Vec4I& q : quads) {
    const int a = static_cast<int>(q[0]), b = static_cast<int>(q[1]), c = static_cast<int>(q[2]),
              d = static_cast<int>(q[3]);
    if ((V[a] - V[c]).squaredNorm() <= (V[b] - V[d]).squaredNorm()) {
      out.mesh.triangles.emplace_back(a, b, c);
      out.mesh.triangles.emplace_back(a, c, d);
    } else {
      out.mesh.triangles.emplace_back(a, b, d);
      out.mesh.triangles.emplace_back(b, c, d);
    }
  }
  if (analyseMesh(out.mesh).volume < 0) {
    for (Eigen::Vector3i& t : out.mesh.triangles) std::swap(t[1], t[2]);
  }

  // Landmarks (right side). Entry: in the frontal horn, 5 mm behind its tip region, pointing at
  // the centre line 30 mm further back (posteriorly along the body), as a Kocher's-point
  // trajectory reaches it. Among the entries tried (tests/scene), this one gives the highest
  // share of collision-free random configurations of the default robot.
  auto nearestSample = [&](double y, std::size_t from, std::size_t to) {
    std::size_t best = from;
    for (std::size_t i = from; i < to; ++i) {
      if (std::abs(samples[i].c.y() - y) < std::abs(samples[best].c.y() - y)) best = i;
    }
    return best;
  };
  const double entry_y = options.preset == VentriclePreset::kNormal ? 33.0 : 37.0;
  const std::size_t e = nearestSample(entry_y, 0, n_main);
  const std::size_t ahead = nearestSample(entry_y - 30.0, 0, n_main);
  out.landmarks.entry_W = 1e-3 * samples[e].c;
  out.landmarks.entry_dir_W = (samples[ahead].c - samples[e].c).normalized();
  // Targets: 13 along the floor of the body and atrium (choroid plexus), from the foramen of
  // Monro (y = 18) to the atrium (y = -30), 55% of the way from the centre to the floor.
  const std::size_t t0 = nearestSample(18.0, 0, n_main), t1 = nearestSample(-30.0, 0, n_main);
  for (int k = 0; k < 13; ++k) {
    const std::size_t i = t0 + static_cast<std::size_t>(std::llround((t1 - t0) * (k / 12.0)));
    const Sample& s = samples[i];
    out.landmarks.floor_targets_W.push_back(1e-3 * (s.c - 0.55 * s.b * s.u));
  }
  return out;
}

}  // namespace ctr::anatomy
