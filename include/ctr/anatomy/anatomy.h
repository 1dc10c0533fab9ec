#pragma once
// Anatomy model (SPEC 2, paper Sec. II-A): triangle meshes welded, subdivided until every edge is
// shorter than eps_Lat, the vertex set Gamma in a 3-d tree. Immutable after construction and
// shared between threads; every const query is thread safe.
//
// CONTRACT shared with the roadmap, IK and haptics modules: extend, do not break.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ctr::kinematics {
class KinematicsData;
}

namespace ctr::anatomy {

/// What a mesh means for the robot.
enum class MeshRole {
  kCavityWall,          ///< the robot works inside it (ventricle wall): outside is forbidden
  kForbiddenStructure,  ///< the robot must stay outside it (septum, vessels)
};

/// Margin rule of (1).
enum class MarginRule {
  kGuaranteed,  ///< eps_Arc/2 + eps_Lat/sqrt(3): d_col never exceeds the exact clearance
  kPaper,       ///< || 0.5 [eps_Arc, eps_Lat] ||_2 as printed in the paper
};

/// Result of a nearest-surface query.
struct NearestResult {
  double distance = 0;                                 ///< to the nearest Gamma vertex [m]
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();   ///< that vertex, world frame [m]
  Eigen::Vector3d normal_W = Eigen::Vector3d::Zero();  ///< outward surface normal there
  int mesh = -1;                                       ///< which mesh it belongs to
};

/// Options of d_col (1).
struct CollisionOptions {
  double arc_step = 1e-3;  ///< eps_Arc of the shape [m]
  MarginRule margin = MarginRule::kGuaranteed;
  /// Stop as soon as d_col is known to be below this value [m] (the acceptance threshold);
  /// the returned value is then some value below it. -infinity: exact minimum.
  double early_exit_below = -1e300;
};

/// Indexed triangle mesh, metres. Triangles are counter-clockwise seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   ///< [m]
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices
};

/// Length unit of a mesh file (`units: mm|m` in a scene).
enum class LengthUnit { kMillimetre, kMetre };
/// "mm" or "m"; throws std::invalid_argument otherwise.
LengthUnit parseLengthUnit(const std::string& text);
/// Metres per file unit.
double metresPerUnit(LengthUnit unit);

/// What `ctrguide anatomy info` prints; computed on the welded mesh.
struct MeshReport {
  int input_vertices = 0;  ///< vertices as stored in the file (STL: 3 per face)
  int vertices = 0;        ///< after welding by position
  int triangles = 0;
  int non_finite_vertices = 0;
  int degenerate_triangles = 0;  ///< repeated index or zero area
  int open_edges = 0;            ///< used by one triangle
  int non_manifold_edges = 0;    ///< used by more than two triangles
  int inconsistent_edges = 0;    ///< used twice in the same direction (orientation flips)
  int components = 0;            ///< edge-connected triangle components
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();  ///< [m]
  double area = 0;                                     ///< [m^2]
  double volume = 0;    ///< signed enclosed volume [m^3] (> 0: normals point out)
  double max_edge = 0;  ///< longest edge [m]
  bool watertight() const { return open_edges == 0 && non_manifold_edges == 0; }
};

/// Welds a triangle soup by exact vertex position (STL faces share no vertices).
TriangleMesh weldByPosition(const std::vector<Eigen::Vector3d>& vertices,
                            const std::vector<Eigen::Vector3i>& triangles);
/// Counts, topology, bounding box, area and volume of a mesh.
MeshReport analyseMesh(const TriangleMesh& mesh, int input_vertices = -1);
/// Loads STL (ASCII or binary), OBJ or PLY with assimp, scales to metres and welds. Throws
/// std::runtime_error "PATH: reason" when unreadable, empty, non-finite, or when the bounding
/// box lies outside 1 mm..1 m (with a hint about `units`). Open or non-manifold edges are
/// reported in *report, not refused here. A `.mat` path is read by loadMatMesh with no
/// variable name (the file's only face-vertex struct).
TriangleMesh loadMesh(const std::string& path, LengthUnit units, MeshReport* report = nullptr);
/// Whether path names a MATLAB MAT file (extension `.mat`, any case).
bool isMatFile(const std::string& path);
/// Loads a face-vertex struct (MATLAB's patch form: `faces` K x 3, 1-based; `vertices` M x 3)
/// named variable from a MAT file, v5/v6/v7 or v7.3 (HDF5), through matio; then as loadMesh:
/// scaled to metres, welded, the same bounding-box check. Fields of any real numeric class;
/// names `faces`/`vertices`, or failing that the same ignoring case (`Faces`, `Vertices`, as
/// MATLAB's get(patch) gives). An empty variable picks the file's only struct with such fields.
/// Throws std::runtime_error "PATH: reason" (docs/anatomy.md lists what is refused).
TriangleMesh loadMatMesh(const std::string& path, const std::string& variable, LengthUnit units,
                         MeshReport* report = nullptr);
/// Writes binary STL, coordinates multiplied by 1/metresPerUnit(units).
void writeStl(const TriangleMesh& mesh, const std::string& path,
              LengthUnit units = LengthUnit::kMillimetre);
/// Splits every triangle uniformly until all edges are shorter than max_edge [m]. vertex_origin,
/// if given, receives for each new vertex the index of an input triangle that contains it.
TriangleMesh subdivide(const TriangleMesh& mesh, double max_edge,
                       std::vector<int>* vertex_origin = nullptr);

/// One mesh of an anatomy.
struct MeshSpec {
  std::string name;  ///< file name or generator preset, for messages
  TriangleMesh mesh;
  MeshRole role = MeshRole::kCavityWall;
};

/// A mesh file of an anatomy (scenes list these).
struct MeshFile {
  std::string path;
  LengthUnit units = LengthUnit::kMillimetre;
  MeshRole role = MeshRole::kCavityWall;
  /// MAT files only: the face-vertex struct's name (empty: the file's only one). Must be empty
  /// for other formats.
  std::string variable;
};

/// Loads one mesh file: loadMatMesh for a `.mat` path (with file.variable), else loadMesh.
/// Throws std::runtime_error "PATH: reason", also for a variable given with a non-MAT file.
TriangleMesh loadMeshFile(const MeshFile& file, MeshReport* report = nullptr);

/// Construction options.
struct AnatomyOptions {
  double lattice_step = 1e-3;  ///< eps_Lat [m]: every subdivided edge is shorter
  double grid_step = 1e-3;     ///< step of the conservative distance/inside grid [m]
};

/// Immutable anatomy model: meshes, Gamma in a 3-d tree per mesh, and a coarse grid holding the
/// exact nearest-vertex distance and the inside/outside label at its nodes (used only where it
/// is provably right; see docs/anatomy.md). Construct once, share as shared_ptr<const Anatomy>.
class Anatomy {
 public:
  /// Builds from meshes (metres). Throws std::invalid_argument naming the mesh when it is empty
  /// or not closed (the inside test needs closed surfaces). Inward-facing meshes are flipped.
  Anatomy(std::vector<MeshSpec> meshes, const AnatomyOptions& options = {});
  ~Anatomy();
  Anatomy(const Anatomy&) = delete;
  Anatomy& operator=(const Anatomy&) = delete;

  /// Loads the files (loadMeshFile) and builds.
  static std::shared_ptr<const Anatomy> fromFiles(const std::vector<MeshFile>& files,
                                                  const AnatomyOptions& options = {});

  double latticeStep() const;  ///< eps_Lat [m]
  int numMeshes() const;
  const std::string& meshName(int mesh) const;
  MeshRole meshRole(int mesh) const;
  /// Welded input mesh (oriented outwards), world frame [m].
  const TriangleMesh& mesh(int mesh) const;
  /// Report of the welded input mesh.
  const MeshReport& meshReport(int mesh) const;
  /// Number of Gamma vertices (all meshes).
  int numLatticePoints() const;
  /// Gamma vertex of a mesh (index into that mesh's lattice) [m].
  const Eigen::Vector3d& latticePoint(int mesh, int index) const;
  int numLatticePoints(int mesh) const;
  /// Content hash: lattice step, roles and every vertex and triangle.
  std::uint64_t hash() const;
  /// Axis-aligned bounds of all meshes [m].
  Eigen::AlignedBox3d bounds() const;

  /// Nearest Gamma vertex over all meshes. Thread safe, allocation free.
  NearestResult nearest(const Eigen::Vector3d& p_W) const;
  /// The k nearest Gamma vertices over all meshes, closest first (allocates).
  std::vector<NearestResult> kNearest(const Eigen::Vector3d& p_W, int k) const;
  /// All Gamma vertices within radius [m], closest first (allocates).
  std::vector<NearestResult> withinRadius(const Eigen::Vector3d& p_W, double radius) const;

  /// Whether p_W lies inside the closed surface of one mesh (exact for closed meshes: grid label
  /// where provably valid, else the angle-weighted pseudo-normal of the closest triangle).
  bool insideMesh(const Eigen::Vector3d& p_W, int mesh) const;
  /// Whether p_W lies in the free space: inside some cavity wall (when there is one) and outside
  /// every forbidden structure. A point that has crossed a wall is never free.
  bool inside(const Eigen::Vector3d& p_W) const;
  /// +d_NN in free space, -d_NN outside it [m] (d_NN: distance to the nearest Gamma vertex).
  double signedDistance(const Eigen::Vector3d& p_W) const;
  /// Exact distance to the closest point of the input triangles of a mesh [m] (slow-ish:
  /// radius search; for tests, tools and renderers).
  double surfaceDistance(const Eigen::Vector3d& p_W, int mesh) const;

  /// d_col (1) over n centre-line points p_B (base frame) with radii r [m]; see
  /// collisionDistance below. Thread safe, allocation free.
  double collisionDistance(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d* p_B,
                           const double* radius, int n, const CollisionOptions& options) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Margin of (1) for the given rule [m].
double collisionMargin(MarginRule rule, double arc_step, double lattice_step);

/// d_col of (1) for the centre line held in shape (base frame), robot base at X_WB. Signed:
/// a point that has crossed a cavity wall or entered a forbidden structure gives a negative
/// value at most -(its radius + margin). Thread safe.
double collisionDistance(const Anatomy& anatomy, const Eigen::Isometry3d& X_WB,
                         const kinematics::KinematicsData& shape, const CollisionOptions& options);

}  // namespace ctr::anatomy
