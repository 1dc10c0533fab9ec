#pragma once
// The roadmap file (docs/roadmap.md): magic "CTRRMAP\0", version, section table, an XXH3-64
// checksum per section, the hashes of the robot, the scene (anatomy, base pose, thresholds)
// and the build parameters. Written atomically (temporary file, fsync, rename); opened by
// mmap. Roadmap is immutable and shared read-only (std::shared_ptr<const Roadmap>).

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ctr/roadmap/local_planner.h"
#include "ctr/roadmap/types.h"

namespace ctr::roadmap {

/// 2: vertices sampled with (5) as a power (SPEC 3, corrected). Version-1 files sampled it as
/// a product (dense near the base, sparse where the targets are) and are refused: rebuild.
inline constexpr std::uint32_t kFileVersion = 2;

/// A file that cannot be used: message names the file and the reason.
class RoadmapFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Timings and context of a build, stored in the file.
struct BuildInfo {
  double sampling_s = 0, centreline_s = 0, edges_s = 0, total_s = 0;  ///< wall [s]
  std::uint32_t threads = 0, ranks = 1;
  PlannerStats planner;
};

/// Everything written to a roadmap file.
struct RoadmapContents {
  std::uint64_t robot_hash = 0, anatomy_hash = 0, scene_hash = 0;
  std::string robot_name, scene_name;
  RandomParams random;
  EdgeParams edge_params;
  double centreline_step = 1e-3;
  std::vector<StageStats> stages;
  std::uint64_t goal_hash = 0;  ///< goalHash of the build (0: no goal stage)
  const VertexSet* vertices = nullptr;
  const CsrGraph* graph = nullptr;
  BuildInfo info;
};

/// The contents of a roadmap built for `problem`: its identity (robot, anatomy and scene hashes
/// and names, centre-line step), the build parameters, the stage statistics, and pointers to
/// vertices and graph (which must outlive the writeRoadmap call).
RoadmapContents roadmapContents(const SamplingProblem& problem, const RandomParams& random,
                                const EdgeParams& edges, const std::vector<StageStats>& stages,
                                const VertexSet& vertices, const CsrGraph& graph,
                                const BuildInfo& info = {});

/// Hash of the build parameters (schedule, random stream, edge parameters, dims, step, and the
/// goal stage's goalHash when it is not 0).
std::uint64_t paramsHash(const Dims& dims, const std::vector<StageStats>& stages,
                         const RandomParams& random, const EdgeParams& edges,
                         double centreline_step, std::uint64_t goal_hash = 0);

/// Writes atomically: path + ".tmp.<pid>", fsync, rename over path, fsync the directory.
/// Throws std::runtime_error on I/O failure (the previous file, if any, is untouched).
void writeRoadmap(const std::string& path, const RoadmapContents& contents);

/// Identity the caller expects (0: do not check).
struct ExpectedIdentity {
  std::uint64_t robot_hash = 0;
  std::uint64_t anatomy_hash = 0;
  std::uint64_t scene_hash = 0;
};

struct OpenOptions {
  /// true: verify every section's checksum and every neighbour index on open (full
  /// verification); false: header, table, small sections and CSR offsets only (fast open:
  /// call verify() before trusting vertex or edge data from an unverified source).
  bool verify = true;
};

/// Read-only view of a memory-mapped roadmap file.
class Roadmap {
 public:
  /// Opens and validates; throws RoadmapFileError with a clear message (never crashes) for a
  /// missing, truncated, corrupted, foreign or mismatched (robot / scene) file.
  static std::shared_ptr<const Roadmap> open(const std::string& path,
                                             const ExpectedIdentity& expected = {},
                                             const OpenOptions& options = {});
  ~Roadmap();
  Roadmap(const Roadmap&) = delete;
  Roadmap& operator=(const Roadmap&) = delete;

  /// Full verification (all checksums, neighbour ranges, finite values); throws on failure.
  void verify() const;

  std::size_t numVertices() const { return n_; }
  std::uint64_t numEdges() const { return offsets_[n_] / 2; }
  const Dims& dims() const { return dims_; }
  std::uint64_t robotHash() const { return robot_hash_; }
  std::uint64_t anatomyHash() const { return anatomy_hash_; }
  std::uint64_t sceneHash() const { return scene_hash_; }
  std::uint64_t paramsHash() const { return params_hash_; }
  const std::string& robotName() const { return robot_name_; }
  const std::string& sceneName() const { return scene_name_; }
  const std::string& path() const { return path_; }
  std::uint64_t fileSize() const { return size_; }

  /// Tip position of vertex i, base frame [m].
  Eigen::Map<const Eigen::Vector3d> tip(std::size_t i) const {
    return Eigen::Map<const Eigen::Vector3d>(tip_ + 3 * i);
  }
  /// Section extensions of vertex i [m] (dims().num_sections).
  Eigen::Map<const Eigen::VectorXd> phi(std::size_t i) const {
    return {phi_ + i * dims_.num_sections, dims_.num_sections};
  }
  /// Tip angles alpha^T of vertex i [rad] (dims().num_tubes).
  Eigen::Map<const Eigen::VectorXd> alphaTip(std::size_t i) const {
    return {alpha_tip_ + i * dims_.num_tubes, dims_.num_tubes};
  }
  /// Base (actuator) angles alpha^B of vertex i [rad] (dims().num_tubes).
  Eigen::Map<const Eigen::VectorXd> alphaBase(std::size_t i) const {
    return {alpha_base_ + i * dims_.num_tubes, dims_.num_tubes};
  }
  float dCol(std::size_t i) const { return d_col_[i]; }          ///< [m]
  float dSta(std::size_t i) const { return d_sta_[i]; }          ///< [rad]
  std::uint8_t stage(std::size_t i) const { return stage_[i]; }  ///< schedule index
  /// A copy of every vertex (the local planner's and the tests' input; the file stays mapped).
  VertexSet vertexSet() const;

  /// Neighbours of vertex i with the weights (9) of the connecting edges.
  struct Neighbours {
    const std::uint32_t* ids;
    const float* weights;
    std::size_t size;
  };
  Neighbours neighbours(std::size_t i) const {
    return {neighbours_ + offsets_[i], weights_ + offsets_[i],
            static_cast<std::size_t>(offsets_[i + 1] - offsets_[i])};
  }
  const std::uint64_t* csrOffsets() const { return offsets_; }
  const std::uint32_t* csrNeighbours() const { return neighbours_; }

  const std::vector<StageStats>& stages() const { return stages_; }
  const EdgeParams& edgeParams() const { return edge_params_; }
  const BuildInfo& buildInfo() const { return info_; }
  bool seeded() const { return seeded_; }
  std::uint64_t seed() const { return seed_; }
  double centrelineStep() const { return centreline_step_; }

 private:
  Roadmap() = default;
  void load(const ExpectedIdentity& expected, const OpenOptions& options);
  std::string path_;
  void* map_ = nullptr;
  std::uint64_t size_ = 0;
  std::size_t n_ = 0;
  Dims dims_;
  std::uint64_t robot_hash_ = 0, anatomy_hash_ = 0, scene_hash_ = 0, params_hash_ = 0;
  std::string robot_name_, scene_name_;
  const double *phi_ = nullptr, *alpha_tip_ = nullptr, *alpha_base_ = nullptr, *tip_ = nullptr;
  const float *d_col_ = nullptr, *d_sta_ = nullptr, *weights_ = nullptr;
  const std::uint8_t* stage_ = nullptr;
  const std::uint64_t* offsets_ = nullptr;
  const std::uint32_t* neighbours_ = nullptr;
  std::vector<StageStats> stages_;
  EdgeParams edge_params_;
  BuildInfo info_;
  bool seeded_ = false;
  std::uint64_t seed_ = 0;
  double centreline_step_ = 0;
};

}  // namespace ctr::roadmap
