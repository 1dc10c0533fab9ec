#include "ctr/roadmap/roadmap.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <sstream>

#include <xxhash.h>

#include "ctr/core/write_all.h"
#include "ctr/roadmap/goal.h"

namespace ctr::roadmap {
namespace {

constexpr char kMagic[8] = {'C', 'T', 'R', 'R', 'M', 'A', 'P', '\0'};
constexpr std::uint32_t kEndianMark = 0x01020304u;
constexpr std::uint64_t kAlign = 64;

enum SectionId : std::uint32_t {
  kMeta = 1,
  kStages = 2,
  kNames = 3,
  kPhi = 10,
  kAlphaTip = 11,
  kAlphaBase = 12,
  kTip = 13,
  kDCol = 14,
  kDSta = 15,
  kStage = 16,
  kCsrOffsets = 20,
  kCsrNeighbours = 21,
  kCsrWeights = 22,
};

struct FileHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t endian;
  std::uint32_t header_size;
  std::uint32_t num_sections;
  std::uint64_t file_size;
  std::uint64_t robot_hash;
  std::uint64_t scene_hash;
  std::uint64_t params_hash;
  std::uint64_t table_checksum;   ///< XXH3 of the section table
  std::uint64_t header_checksum;  ///< XXH3 of this header with this field zero
  std::uint64_t anatomy_hash;
  std::uint8_t reserved[48];
};
static_assert(sizeof(FileHeader) == 128, "header layout");

struct SectionEntry {
  std::uint32_t id;
  std::uint32_t elem_size;
  std::uint64_t offset;
  std::uint64_t size;
  std::uint64_t checksum;
};
static_assert(sizeof(SectionEntry) == 32, "table layout");

struct MetaBlock {
  std::uint64_t num_vertices;
  std::uint64_t num_entries;  ///< CSR entries (2 x edges)
  std::uint32_t num_sections_dof, num_tubes, num_stages, k_e;
  std::uint32_t seeded, threads, ranks, block_size;
  std::uint64_t seed;
  double eps_min, eps_max, delta_phi, delta_alpha, eps_cl, w_phi, w_alpha, w_cl;
  double centreline_step;
  double sampling_s, centreline_s, edges_s, total_s;
  std::uint64_t candidates, passed, selected, edges;
  double select_s, csr_s;
  std::uint64_t max_candidates;
};

/// The meta block of a roadmap whose edges are not the mutual selections (EdgeRule): the
/// version-2 block followed by the rule. Mutual roadmaps keep the plain block, so that they are
/// the bytes they were before the rule existed; a reader takes either size.
struct MetaBlockWithRule {
  MetaBlock meta;
  std::uint64_t edge_rule;
};

struct StageBlock {
  double gamma, d_col, d_sta;
  std::uint64_t target, accepted, evaluated;
  double wall_s, cpu_s;
};

std::uint64_t alignUp(std::uint64_t x) { return (x + kAlign - 1) / kAlign * kAlign; }

struct Blob {
  std::uint32_t id;
  std::uint32_t elem_size;
  const void* data;
  std::uint64_t size;
};

std::string hex(std::uint64_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

std::uint64_t paramsHash(const Dims& dims, const std::vector<StageStats>& stages,
                         const RandomParams& random, const EdgeParams& e, double step,
                         std::uint64_t goal_hash) {
  std::ostringstream os;
  os.precision(17);
  os << "dims " << dims.num_sections << ' ' << dims.num_tubes << " seeded " << random.seeded << ' '
     << (random.seeded ? random.seed : 0) << " block " << random.block_size;
  for (const auto& s : stages) {
    os << " stage " << s.gamma << ' ' << s.target << ' ' << s.thresholds.d_col << ' '
       << s.thresholds.d_sta;
  }
  os << " edges " << e.max_candidates << ' ' << e.eps_min << ' ' << e.eps_max << ' ' << e.delta_phi
     << ' ' << e.delta_alpha << ' ' << e.eps_cl << ' ' << e.w_phi << ' ' << e.w_alpha << ' '
     << e.w_cl << ' ' << e.k_e << " step " << step;
  if (e.rule != EdgeRule::kMutual) os << " rule " << static_cast<int>(e.rule);
  if (goal_hash != 0) os << " goal " << goal_hash;
  const std::string s = os.str();
  return XXH3_64bits(s.data(), s.size());
}

RoadmapContents roadmapContents(const SamplingProblem& problem, const RandomParams& random,
                                const EdgeParams& edges, const std::vector<StageStats>& stages,
                                const VertexSet& vertices, const CsrGraph& graph,
                                const BuildInfo& info) {
  RoadmapContents rc;
  rc.robot_hash = problem.robot_hash;
  rc.anatomy_hash = problem.anatomy_hash;
  rc.scene_hash = problem.scene_hash;
  rc.robot_name = problem.robot_name;
  rc.scene_name = problem.scene_name;
  rc.random = random;
  rc.edge_params = edges;
  rc.centreline_step = problem.centreline_step;
  rc.stages = stages;
  rc.vertices = &vertices;
  rc.graph = &graph;
  rc.info = info;
  return rc;
}

void writeRoadmap(const std::string& path, const RoadmapContents& c) {
  if (!c.vertices || !c.graph) throw std::invalid_argument("writeRoadmap: missing data");
  const VertexSet& v = *c.vertices;
  const CsrGraph& g = *c.graph;
  const std::size_t n = v.size();
  if (g.offsets.size() != n + 1) throw std::invalid_argument("writeRoadmap: CSR size mismatch");

  MetaBlock meta{};
  meta.num_vertices = n;
  meta.num_entries = g.neighbours.size();
  meta.num_sections_dof = static_cast<std::uint32_t>(v.dims.num_sections);
  meta.num_tubes = static_cast<std::uint32_t>(v.dims.num_tubes);
  meta.num_stages = static_cast<std::uint32_t>(c.stages.size());
  meta.k_e = static_cast<std::uint32_t>(c.edge_params.k_e);
  meta.seeded = c.random.seeded;
  meta.threads = c.info.threads;
  meta.ranks = c.info.ranks;
  meta.block_size = c.random.block_size;
  meta.seed = c.random.seeded ? c.random.seed : 0;
  const EdgeParams& e = c.edge_params;
  meta.eps_min = e.eps_min;
  meta.eps_max = e.eps_max;
  meta.delta_phi = e.delta_phi;
  meta.delta_alpha = e.delta_alpha;
  meta.eps_cl = e.eps_cl;
  meta.w_phi = e.w_phi;
  meta.w_alpha = e.w_alpha;
  meta.w_cl = e.w_cl;
  meta.centreline_step = c.centreline_step;
  meta.sampling_s = c.info.sampling_s;
  meta.centreline_s = c.info.centreline_s;
  meta.edges_s = c.info.edges_s;
  meta.total_s = c.info.total_s;
  meta.candidates = c.info.planner.candidates;
  meta.passed = c.info.planner.passed;
  meta.selected = c.info.planner.selected;
  meta.edges = g.numEdges();
  meta.select_s = c.info.planner.select_s;
  meta.csr_s = c.info.planner.csr_s;
  meta.max_candidates = static_cast<std::uint64_t>(std::max(0, e.max_candidates));
  const MetaBlockWithRule meta_with_rule{meta, static_cast<std::uint64_t>(e.rule)};
  const bool with_rule = e.rule != EdgeRule::kMutual;
  std::vector<StageBlock> stages;
  for (const auto& s : c.stages) {
    stages.push_back({s.gamma, s.thresholds.d_col, s.thresholds.d_sta, s.target, s.accepted,
                      s.evaluated, s.wall_s, s.cpu_s});
  }
  std::string names = c.robot_name;
  names.push_back('\0');
  names += c.scene_name;

  const std::vector<Blob> blobs = {
      with_rule ? Blob{kMeta, 1, &meta_with_rule, sizeof meta_with_rule}
                : Blob{kMeta, 1, &meta, sizeof meta},
      {kStages, sizeof(StageBlock), stages.data(), stages.size() * sizeof(StageBlock)},
      {kNames, 1, names.data(), names.size()},
      {kPhi, 8, v.phi.data(), v.phi.size() * 8},
      {kAlphaTip, 8, v.alpha_tip.data(), v.alpha_tip.size() * 8},
      {kAlphaBase, 8, v.alpha_base.data(), v.alpha_base.size() * 8},
      {kTip, 8, v.tip.data(), v.tip.size() * 8},
      {kDCol, 4, v.d_col.data(), v.d_col.size() * 4},
      {kDSta, 4, v.d_sta.data(), v.d_sta.size() * 4},
      {kStage, 1, v.stage.data(), v.stage.size()},
      {kCsrOffsets, 8, g.offsets.data(), g.offsets.size() * 8},
      {kCsrNeighbours, 4, g.neighbours.data(), g.neighbours.size() * 4},
      {kCsrWeights, 4, g.weights.data(), g.weights.size() * 4},
  };
  std::vector<SectionEntry> table;
  std::uint64_t pos = alignUp(sizeof(FileHeader) + blobs.size() * sizeof(SectionEntry));
  for (const auto& b : blobs) {
    table.push_back({b.id, b.elem_size, pos, b.size, XXH3_64bits(b.data, b.size)});
    pos = alignUp(pos + b.size);
  }
  FileHeader h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kFileVersion;
  h.endian = kEndianMark;
  h.header_size = sizeof(FileHeader);
  h.num_sections = static_cast<std::uint32_t>(table.size());
  h.file_size = pos;
  h.robot_hash = c.robot_hash;
  h.scene_hash = c.scene_hash;
  h.anatomy_hash = c.anatomy_hash;
  h.params_hash =
      paramsHash(v.dims, c.stages, c.random, c.edge_params, c.centreline_step, c.goal_hash);
  h.table_checksum = XXH3_64bits(table.data(), table.size() * sizeof(SectionEntry));
  h.header_checksum = XXH3_64bits(&h, sizeof h);

  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot create: " + std::strerror(errno));
  try {
    core::writeAll(fd, &h, sizeof h, tmp);
    core::writeAll(fd, table.data(), table.size() * sizeof(SectionEntry), tmp);
    std::uint64_t at = sizeof h + table.size() * sizeof(SectionEntry);
    static const char zeros[kAlign] = {};
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      core::writeAll(fd, zeros, table[i].offset - at, tmp);
      core::writeAll(fd, blobs[i].data, blobs[i].size, tmp);
      at = table[i].offset + blobs[i].size;
    }
    core::writeAll(fd, zeros, pos - at, tmp);
    if (::fsync(fd) != 0) throw std::runtime_error(tmp + ": fsync failed");
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename the finished file into place: " + why);
  }
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

// ---------------------------------------------------------------------------------------------
std::shared_ptr<const Roadmap> Roadmap::open(const std::string& path,
                                             const ExpectedIdentity& expected,
                                             const OpenOptions& options) {
  std::shared_ptr<Roadmap> r(new Roadmap());
  r->path_ = path;
  r->load(expected, options);
  return r;
}

Roadmap::~Roadmap() {
  if (map_) ::munmap(map_, size_);
}

namespace {
[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw RoadmapFileError(path + ": " + why);
}
}  // namespace

void Roadmap::load(const ExpectedIdentity& expected, const OpenOptions& options) {
  const std::string& p = path_;
  int fd = ::open(p.c_str(), O_RDONLY);
  if (fd < 0) fail(p, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    fail(p, "not a regular file");
  }
  size_ = static_cast<std::uint64_t>(st.st_size);
  if (size_ < sizeof(FileHeader)) {
    ::close(fd);
    fail(p, "not a roadmap file (too short: " + std::to_string(size_) + " bytes)");
  }
  void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (m == MAP_FAILED) fail(p, std::string("mmap failed: ") + std::strerror(errno));
  map_ = m;
  const auto* base = static_cast<const unsigned char*>(map_);
  FileHeader h;
  std::memcpy(&h, base, sizeof h);
  if (std::memcmp(h.magic, kMagic, 8) != 0) fail(p, "not a CTRGuide roadmap file (bad magic)");
  if (h.endian != kEndianMark) fail(p, "written on a machine of other byte order");
  if (h.version != kFileVersion) {
    fail(p, "roadmap format version " + std::to_string(h.version) + ", this program reads " +
                std::to_string(kFileVersion) + "; rebuild it");
  }
  {
    FileHeader z = h;
    z.header_checksum = 0;
    if (XXH3_64bits(&z, sizeof z) != h.header_checksum)
      fail(p, "header checksum mismatch (corrupted)");
  }
  if (h.file_size != size_) {
    fail(p, "truncated or extended: header says " + std::to_string(h.file_size) +
                " bytes, file has " + std::to_string(size_));
  }
  if (h.header_size != sizeof(FileHeader) || h.num_sections == 0 || h.num_sections > 64 ||
      sizeof(FileHeader) + h.num_sections * sizeof(SectionEntry) > size_) {
    fail(p, "section table out of bounds (corrupted)");
  }
  std::vector<SectionEntry> table(h.num_sections);
  std::memcpy(table.data(), base + sizeof(FileHeader), table.size() * sizeof(SectionEntry));
  if (XXH3_64bits(table.data(), table.size() * sizeof(SectionEntry)) != h.table_checksum) {
    fail(p, "section table checksum mismatch (corrupted)");
  }
  // Every entry (known id or not: verify() hashes them all) must lie inside the file.
  for (const auto& e : table) {
    if (e.offset > size_ || e.size > size_ - e.offset) {
      fail(p, "section " + std::to_string(e.id) + " out of bounds (corrupted)");
    }
  }
  robot_hash_ = h.robot_hash;
  scene_hash_ = h.scene_hash;
  anatomy_hash_ = h.anatomy_hash;
  params_hash_ = h.params_hash;
  auto find = [&](std::uint32_t id, const char* name) -> const SectionEntry& {
    for (const auto& e : table) {
      if (e.id == id) {
        if (e.offset % 8 != 0 || e.offset > size_ || e.size > size_ - e.offset) {
          fail(p, std::string("section ") + name + " out of bounds (corrupted)");
        }
        return e;
      }
    }
    fail(p, std::string("section ") + name + " missing");
  };
  auto check = [&](const SectionEntry& e, const char* name) {
    if (XXH3_64bits(base + e.offset, e.size) != e.checksum) {
      fail(p, std::string("section ") + name + " checksum mismatch (corrupted)");
    }
  };
  const SectionEntry& meta_e = find(kMeta, "meta");
  check(meta_e, "meta");
  if (meta_e.size != sizeof(MetaBlock) && meta_e.size != sizeof(MetaBlockWithRule))
    fail(p, "meta section has the wrong size");
  MetaBlock meta;
  std::memcpy(&meta, base + meta_e.offset, sizeof meta);
  EdgeRule rule = EdgeRule::kMutual;
  if (meta_e.size == sizeof(MetaBlockWithRule)) {
    std::uint64_t r = 0;
    std::memcpy(&r, base + meta_e.offset + offsetof(MetaBlockWithRule, edge_rule), sizeof r);
    if (r != static_cast<std::uint64_t>(EdgeRule::kMutual) &&
        r != static_cast<std::uint64_t>(EdgeRule::kUnion))
      fail(p, "meta section names an unknown edge rule " + std::to_string(r) + " (corrupted)");
    rule = static_cast<EdgeRule>(r);
  }
  if (meta.num_sections_dof < 1 || meta.num_sections_dof > kMaxSections || meta.num_tubes < 1 ||
      meta.num_tubes > kMaxTubes || meta.num_vertices >= 0xFFFFFFFFull) {
    fail(p, "meta section holds impossible dimensions");
  }
  n_ = meta.num_vertices;
  dims_ = {static_cast<int>(meta.num_sections_dof), static_cast<int>(meta.num_tubes)};
  const SectionEntry& st_e = find(kStages, "stages");
  check(st_e, "stages");
  if (std::uint64_t{meta.num_stages} * sizeof(StageBlock) != st_e.size)
    fail(p, "stages section has the wrong size");
  for (std::uint32_t i = 0; i < meta.num_stages; ++i) {
    StageBlock b;
    std::memcpy(&b, base + st_e.offset + i * sizeof b, sizeof b);
    StageStats s;
    s.gamma = b.gamma;
    s.thresholds = {b.d_col, b.d_sta};
    s.target = b.target;
    s.accepted = b.accepted;
    s.evaluated = b.evaluated;
    s.wall_s = b.wall_s;
    s.cpu_s = b.cpu_s;
    stages_.push_back(s);
  }
  const SectionEntry& names_e = find(kNames, "names");
  check(names_e, "names");
  {
    std::string names(reinterpret_cast<const char*>(base + names_e.offset), names_e.size);
    const auto z = names.find('\0');
    robot_name_ = names.substr(0, z);
    scene_name_ = z == std::string::npos ? "" : names.substr(z + 1);
  }
  edge_params_ = {meta.eps_min,
                  meta.eps_max,
                  meta.delta_phi,
                  meta.delta_alpha,
                  meta.eps_cl,
                  meta.w_phi,
                  meta.w_alpha,
                  meta.w_cl,
                  static_cast<int>(meta.k_e),
                  static_cast<int>(meta.max_candidates),
                  rule};
  info_.sampling_s = meta.sampling_s;
  info_.centreline_s = meta.centreline_s;
  info_.edges_s = meta.edges_s;
  info_.total_s = meta.total_s;
  info_.threads = meta.threads;
  info_.ranks = meta.ranks;
  info_.planner = {meta.candidates, meta.passed,   meta.selected,
                   meta.edges,      meta.select_s, meta.csr_s};
  seeded_ = meta.seeded != 0;
  seed_ = meta.seed;
  centreline_step_ = meta.centreline_step;

  if (expected.robot_hash && expected.robot_hash != robot_hash_) {
    fail(p, "built for another robot ('" + robot_name_ + "', hash " + hex(robot_hash_) +
                "; expected " + hex(expected.robot_hash) + "): rebuild the roadmap for this robot");
  }
  if (expected.anatomy_hash && expected.anatomy_hash != anatomy_hash_) {
    fail(p, "built for another anatomy (scene '" + scene_name_ + "', anatomy hash " +
                hex(anatomy_hash_) + "; expected " + hex(expected.anatomy_hash) +
                "): rebuild the roadmap for this anatomy");
  }
  if (expected.scene_hash && expected.scene_hash != scene_hash_) {
    fail(p, "built for another scene (base pose or thresholds; '" + scene_name_ + "', hash " +
                hex(scene_hash_) + "; expected " + hex(expected.scene_hash) +
                "): rebuild the roadmap for this scene");
  }

  auto array = [&](std::uint32_t id, const char* name, std::uint64_t count,
                   std::uint32_t elem) -> const void* {
    const SectionEntry& e = find(id, name);
    // count comes from the file: compare it with what the file can hold before multiplying.
    if (count > size_ / elem) {
      fail(p, std::string("section ") + name + ": " + std::to_string(count) +
                  " elements cannot fit in a file of " + std::to_string(size_) + " bytes");
    }
    if (e.elem_size != elem || e.size != count * elem) {
      fail(p, std::string("section ") + name + " has " + std::to_string(e.size) +
                  " bytes, expected " + std::to_string(count * elem));
    }
    if (options.verify) check(e, name);
    return base + e.offset;
  };
  const std::uint64_t n = n_;
  phi_ = static_cast<const double*>(array(kPhi, "phi", n * dims_.num_sections, 8));
  alpha_tip_ = static_cast<const double*>(array(kAlphaTip, "alpha_tip", n * dims_.num_tubes, 8));
  alpha_base_ = static_cast<const double*>(array(kAlphaBase, "alpha_base", n * dims_.num_tubes, 8));
  tip_ = static_cast<const double*>(array(kTip, "tip", n * 3, 8));
  d_col_ = static_cast<const float*>(array(kDCol, "d_col", n, 4));
  d_sta_ = static_cast<const float*>(array(kDSta, "d_sta", n, 4));
  stage_ = static_cast<const std::uint8_t*>(array(kStage, "stage", n, 1));
  offsets_ = static_cast<const std::uint64_t*>(array(kCsrOffsets, "csr_offsets", n + 1, 8));
  // CSR offsets are always checked: the accessors index with them.
  if (offsets_[0] != 0) fail(p, "CSR offsets do not start at 0 (corrupted)");
  // A mutual graph has at most 8 k_E edges per vertex; a union graph, or one with a goal stage
  // (its walk links are edges whatever the selections: addLinks), at most one per other vertex.
  bool goal_stage = false;
  for (const auto& s : stages_) goal_stage = goal_stage || isGoalStage(s);
  const bool bounded = rule == EdgeRule::kMutual && !goal_stage;
  const std::uint64_t max_degree =
      bounded ? 8u * std::uint64_t{meta.k_e} : std::max<std::uint64_t>(n, 1) - 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (offsets_[i + 1] < offsets_[i] || offsets_[i + 1] - offsets_[i] > max_degree) {
      fail(p, bounded
                  ? "CSR offsets are not monotone or exceed 8 k_E per vertex (corrupted)"
                  : "CSR offsets are not monotone or exceed one edge per other vertex (corrupted)");
    }
  }
  if (offsets_[n] != meta.num_entries) fail(p, "CSR offsets disagree with the edge count");
  neighbours_ = static_cast<const std::uint32_t*>(
      array(kCsrNeighbours, "csr_neighbours", meta.num_entries, 4));
  weights_ = static_cast<const float*>(array(kCsrWeights, "csr_weights", meta.num_entries, 4));
  for (std::uint32_t i = 0; i < meta.num_stages; ++i) {
    if (stages_[i].accepted > n) fail(p, "stage counts exceed the vertex count");
  }
  if (options.verify) verify();
}

void Roadmap::verify() const {
  const auto* base = static_cast<const unsigned char*>(map_);
  FileHeader h;
  std::memcpy(&h, base, sizeof h);
  std::vector<SectionEntry> table(h.num_sections);
  std::memcpy(table.data(), base + sizeof(FileHeader), table.size() * sizeof(SectionEntry));
  for (const auto& e : table) {
    if (XXH3_64bits(base + e.offset, e.size) != e.checksum) {
      fail(path_, "section " + std::to_string(e.id) + " checksum mismatch (corrupted)");
    }
  }
  const std::uint64_t m = offsets_[n_];
  for (std::uint64_t e = 0; e < m; ++e) {
    if (neighbours_[e] >= n_) fail(path_, "neighbour index out of range (corrupted)");
    if (!std::isfinite(weights_[e]) || weights_[e] < 0) fail(path_, "edge weight not finite");
  }
  for (std::size_t i = 0; i < 3 * n_; ++i) {
    if (!std::isfinite(tip_[i])) fail(path_, "tip position not finite");
  }
  for (std::size_t i = 0; i < n_; ++i) {
    if (stage_[i] >= stages_.size()) fail(path_, "vertex stage index out of range");
  }
}

VertexSet Roadmap::vertexSet() const {
  VertexSet v;
  v.dims = dims_;
  const std::size_t n = numVertices();
  const auto ns = static_cast<std::size_t>(dims_.num_sections);
  const auto nt = static_cast<std::size_t>(dims_.num_tubes);
  v.phi.assign(phi_, phi_ + n * ns);
  v.alpha_tip.assign(alpha_tip_, alpha_tip_ + n * nt);
  v.alpha_base.assign(alpha_base_, alpha_base_ + n * nt);
  v.tip.assign(tip_, tip_ + 3 * n);
  v.d_col.assign(d_col_, d_col_ + n);
  v.d_sta.assign(d_sta_, d_sta_ + n);
  v.stage.assign(stage_, stage_ + n);
  return v;
}

}  // namespace ctr::roadmap
