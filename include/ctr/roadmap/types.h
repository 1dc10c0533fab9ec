#pragma once
// Roadmap vocabulary (SPEC 3): sampling stages (gamma_phi schedule), acceptance thresholds,
// edge parameters (8)-(9), vertex records and the structure-of-arrays vertex set.
// SI units inside (m, rad); the command line speaks mm and degrees.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ctr/core/limits.h"
#include "ctr/core/thresholds.h"
#include "ctr/core/units.h"

namespace ctr::roadmap {

/// Largest number of sections / tubes a roadmap supports (fixed-size records): the core limits.
using core::kMaxSections;
using core::kMaxTubes;
using core::kPi;

/// Joint-space dimensions of the robot a roadmap is built for.
struct Dims {
  int num_sections = 0;  ///< translations phi (one per section)
  int num_tubes = 0;     ///< rotations (one tip angle and one base angle per tube)
  bool operator==(const Dims& o) const {
    return num_sections == o.num_sections && num_tubes == o.num_tubes;
  }
};

/// Acceptance thresholds of (7): accept iff d_col >= d_col and d_sta >= d_sta.
struct AcceptThresholds {
  double d_col = core::kDColThreshold;  ///< d_col^thres [m]
  double d_sta = core::kDStaThreshold;  ///< d_sta^thres [rad]
};

/// One entry of the sampling schedule: gamma_phi of (5), how many vertices to accept with it,
/// and the thresholds used for it (the coordinator may change them from stage to stage).
struct StageSpec {
  double gamma = 1.0;       ///< gamma_phi in (0, 1]
  std::uint64_t count = 0;  ///< vertices to accept
  AcceptThresholds thresholds;
};

/// The paper's schedule: gamma_phi in {0.12, 0.25, 0.35, 0.70, 0.90}, 209,715 vertices each.
std::vector<StageSpec> paperSchedule(const AcceptThresholds& thresholds = {});

/// Splits `total` vertices over the gamma values (remainder to the first stages).
std::vector<StageSpec> makeSchedule(const std::vector<double>& gammas, std::uint64_t total,
                                    const AcceptThresholds& thresholds);

/// Random-stream parameters. The samples are drawn in fixed-size blocks; block b of stage s
/// uses its own MT19937-32 seeded with std::seed_seq{seed_lo, seed_hi, s, b} (--seed) or with
/// std::seed_seq over the 624 entropy words of the run followed by s, b (default). So a seeded
/// run yields the same vertices however blocks are split over threads and ranks.
struct RandomParams {
  bool seeded = false;
  std::uint64_t seed = 0;                    ///< --seed N
  std::array<std::uint32_t, 624> entropy{};  ///< from std::random_device when not seeded
  std::uint32_t block_size = 4096;           ///< samples per block (the unit of work)
};

/// Fills entropy from std::random_device (624 words).
void drawEntropy(RandomParams& params);

/// Local-planner parameters: criteria (8), weight (9), octant selection (Table V defaults).
/// Weight units: w = f_ee[m] + w_phi[1/m] sum|dphi|[m] + w_alpha[1/deg] sum|dalpha^B|[deg]
/// + w_cl[1/m] h_cl[m], a dimensionless number (the paper's units as printed). Since every
/// term is >= 0, w >= f_ee in metres: the tip distance in metres is an admissible A* heuristic.
/// Which selections of the local planner become edges (docs/roadmap.md, connectivity).
enum class EdgeRule : std::uint8_t {
  /// {j, k} iff j selected k and k selected j: at most 8 k_E edges per vertex.
  kMutual = 0,
  /// {j, k} iff j selected k or k selected j: every selection is an edge (the paper's count of
  /// 8,337,665 "edges" for 1,048,576 vertices is of selections); no degree bound.
  kUnion = 1,
};

/// "mutual" or "union" to the rule; throws std::invalid_argument naming both otherwise.
EdgeRule parseEdgeRule(const std::string& text);

struct EdgeParams {
  double eps_min = 0.2e-3;                    ///< smallest tip distance f_ee [m]
  double eps_max = 4e-3;                      ///< largest tip distance f_ee [m]
  double delta_phi = 5e-3;                    ///< every |dphi| below this [m]
  double delta_alpha = core::degToRad(40.0);  ///< every |wrap(dalpha^B)| below this [rad]
  double eps_cl = 3e-3;                       ///< h_cl below this [m] ([decision] default 3 mm)
  double w_phi = 15.0;                        ///< [1/m]
  double w_alpha = 0.0056;                    ///< [1/deg]
  double w_cl = 20.0;                         ///< [1/m]
  int k_e = 2;                                ///< cheapest edges kept per octant
  /// Candidates examined per vertex: of those in the candidate box (local_planner.h), only the
  /// max_candidates with the nearest tips (0, the default: all). An approximation that bounds
  /// the cost but may lose edges (docs/benchmarks.md, local planning).
  int max_candidates = 0;
  EdgeRule rule = EdgeRule::kMutual;  ///< which selections become edges
};

/// The goal-biased stage (goal.h; docs/roadmap.md, "Goal-biased stage"), run after the gamma_phi
/// stages for a problem with targets. Its vertices come out of the build's total.
struct GoalSpec {
  std::uint64_t budget = 0;           ///< most vertices the stage adds (0: no goal stage)
  std::uint32_t per_target = 30;      ///< vertices wanted with the tip within `radius` of a target
  double radius = 1e-3;               ///< goal radius [m]
  std::uint32_t evaluations = 20000;  ///< evaluator calls per target, at most
  /// Evaluator calls per target of each of the exploration's searches when no walk from the
  /// start's chain reaches (goal.h; 0, the default: no exploration).
  std::uint32_t explore_evaluations = 0;
  /// Vertices the stage may add beyond `budget` for the exploration's bridges (first come,
  /// first served; a bridge uses what earlier targets left of their share first).
  std::uint64_t bridge_budget = 0;
  double link_eps_cl = 3e-3;    ///< (8)'s eps_cl^thres, which every bridge link meets [m]
  AcceptThresholds thresholds;  ///< (7) of the stage (the build's)
};

/// What a scene says about building its roadmap (the scene file's `roadmap:` and thresholds);
/// an empty field leaves the choice to the builder (command.h: defaultGammas, defaultEdgeRule).
struct SceneBuildDefaults {
  AcceptThresholds thresholds;    ///< the scene's (7) thresholds
  std::vector<double> gammas;     ///< `roadmap: gamma_phi:`
  std::optional<EdgeRule> edges;  ///< `roadmap: edges:`
  std::size_t num_targets = 0;    ///< the scene's targets (a goal stage when > 0)
};

/// A goal-stage walk's or cluster's link between two vertices of the roadmap (indices over
/// the earlier stages' vertices followed by the goal stage's, goal.h): each walk vertex to the
/// one kept before it (the walk's seed for the first), each cluster sample to the
/// configuration it was drawn around. The builder keeps every link that meets (8) as an edge
/// whatever the octant selection keeps (local_planner.h addLinks), so the chain start ->
/// target 1 -> target 2 ... stays joined.
struct VertexLink {
  std::uint32_t a = 0, b = 0;
};

/// One accepted configuration. Rotations compared by the local planner are the actuator base
/// angles alpha^B (what the motors do along an edge), wrapped to (-pi, pi].
struct VertexRecord {
  std::array<double, kMaxSections> phi{};      ///< section extensions [m]
  std::array<double, kMaxTubes> alpha_tip{};   ///< tip angles alpha^T [rad] (sampled)
  std::array<double, kMaxTubes> alpha_base{};  ///< base (actuator) angles alpha^B [rad]
  std::array<double, 3> tip{};                 ///< tip position p_BTip, base frame [m]
  float d_col = 0;                             ///< (1) [m]
  float d_sta = 0;                             ///< (4) [rad]
  std::uint8_t stage = 0;                      ///< index into the schedule
};

/// Vertices as structure of arrays (the file's layout). Row i of phi has dims.num_sections
/// entries, of alpha_tip / alpha_base dims.num_tubes, of tip 3.
struct VertexSet {
  Dims dims;
  std::vector<double> phi, alpha_tip, alpha_base, tip;
  std::vector<float> d_col, d_sta;
  std::vector<std::uint8_t> stage;

  std::size_t size() const { return d_col.size(); }
  void reserve(std::size_t n);
  void append(const VertexRecord& v);
  VertexRecord record(std::size_t i) const;
};

/// Statistics of one sampling stage (Table IV's columns and more).
struct StageStats {
  double gamma = 0;
  AcceptThresholds thresholds;
  std::uint64_t target = 0;     ///< vertices asked for
  std::uint64_t accepted = 0;   ///< vertices kept
  std::uint64_t evaluated = 0;  ///< samples evaluated in the blocks that produced them
  double wall_s = 0;            ///< wall time of the stage (this run plus resumed runs)
  double cpu_s = 0;             ///< evaluator time summed over workers
  double acceptance() const {
    return evaluated ? static_cast<double>(accepted) / static_cast<double>(evaluated) : 0.0;
  }
};

}  // namespace ctr::roadmap
