#include "ctr/roadmap/info.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <vector>

#include <xxhash.h>

#include "ctr/roadmap/goal.h"

namespace ctr::roadmap {

std::string describeRoadmap(const Roadmap& r, bool json) {
  const std::size_t n = r.numVertices();
  // Mutual graphs: at most 8 k_E edges per vertex; union graphs: up to the largest degree.
  std::size_t max_deg = 8 * static_cast<std::size_t>(r.edgeParams().k_e);
  for (std::size_t i = 0; i < n; ++i) max_deg = std::max(max_deg, r.neighbours(i).size);
  std::vector<std::uint64_t> hist(max_deg + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t d = r.neighbours(i).size;
    ++hist[std::min<std::size_t>(d, max_deg)];
  }
  std::uint32_t num_comp = 0;
  const auto labels = componentLabels(n, r.csrOffsets(), r.csrNeighbours(), &num_comp);
  std::vector<std::uint64_t> comp_size(num_comp, 0);
  for (auto l : labels) ++comp_size[l];
  std::uint64_t largest = 0, singletons = 0;
  for (auto s : comp_size) {
    largest = std::max(largest, s);
    singletons += s == 1;
  }
  std::vector<std::uint64_t> per_stage(r.stages().size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (r.stage(i) < per_stage.size()) ++per_stage[r.stage(i)];
  }
  // Digest of the vertices' joint values: equal digests, equal vertex sets (in order).
  std::uint64_t digest = 0;
  if (n > 0) {
    const std::uint64_t h1 = XXH3_64bits(r.phi(0).data(), n * r.dims().num_sections * 8);
    const std::uint64_t h2 = XXH3_64bits(r.alphaTip(0).data(), n * r.dims().num_tubes * 8);
    const std::uint64_t both[2] = {h1, h2};
    digest = XXH3_64bits(both, sizeof both);
  }
  const BuildInfo& b = r.buildInfo();
  std::ostringstream os;
  char buf[512];
  if (json) {
    os << "{\n  \"file\": \"" << r.path() << "\",\n  \"file_size_bytes\": " << r.fileSize()
       << ",\n  \"robot\": \"" << r.robotName() << "\",\n  \"scene\": \"" << r.sceneName()
       << "\",\n";
    std::snprintf(buf, sizeof buf,
                  "  \"robot_hash\": \"%016llx\",\n  \"anatomy_hash\": \"%016llx\",\n"
                  "  \"scene_hash\": \"%016llx\",\n  \"params_hash\": \"%016llx\",\n"
                  "  \"vertex_digest\": \"%016llx\",\n",
                  static_cast<unsigned long long>(r.robotHash()),
                  static_cast<unsigned long long>(r.anatomyHash()),
                  static_cast<unsigned long long>(r.sceneHash()),
                  static_cast<unsigned long long>(r.paramsHash()),
                  static_cast<unsigned long long>(digest));
    os << buf;
    os << "  \"vertices\": " << n << ",\n  \"edges\": " << r.numEdges()
       << ",\n  \"directed_selections\": " << b.planner.selected << ",\n  \"edge_rule\": \""
       << (r.edgeParams().rule == EdgeRule::kUnion ? "union" : "mutual") << "\""
       << ",\n  \"seeded\": " << (r.seeded() ? "true" : "false") << ",\n  \"seed\": " << r.seed()
       << ",\n";
    os << "  \"stages\": [";
    for (std::size_t s = 0; s < r.stages().size(); ++s) {
      const auto& st = r.stages()[s];
      std::snprintf(buf, sizeof buf,
                    "%s\n    {\"gamma_phi\": %.6g, \"vertices\": %llu, \"target\": %llu, "
                    "\"evaluated\": %llu, \"acceptance\": %.6g, \"time_s\": %.3f, "
                    "\"cpu_s\": %.3f, \"d_col_thres_mm\": %.6g, \"d_sta_thres_deg\": %.6g}",
                    s ? "," : "", st.gamma, static_cast<unsigned long long>(per_stage[s]),
                    static_cast<unsigned long long>(st.target),
                    static_cast<unsigned long long>(st.evaluated), st.acceptance(), st.wall_s,
                    st.cpu_s, st.thresholds.d_col * 1e3, core::radToDeg(st.thresholds.d_sta));
      os << buf;
    }
    os << "\n  ],\n  \"degree_histogram\": [";
    for (std::size_t d = 0; d < hist.size(); ++d) os << (d ? ", " : "") << hist[d];
    os << "],\n  \"components\": " << num_comp << ",\n  \"largest_component\": " << largest
       << ",\n  \"isolated_vertices\": " << singletons << ",\n";
    std::snprintf(buf, sizeof buf,
                  "  \"build\": {\"sampling_s\": %.3f, \"centreline_s\": %.3f, \"edges_s\": %.3f,"
                  " \"total_s\": %.3f, \"threads\": %u, \"ranks\": %u}\n}\n",
                  b.sampling_s, b.centreline_s, b.edges_s, b.total_s, b.threads, b.ranks);
    os << buf;
    return os.str();
  }
  os << "roadmap " << r.path() << " (" << r.fileSize() << " bytes, "
     << static_cast<double>(r.fileSize()) / 1048576.0 << " MiB)\n";
  os << "  robot '" << r.robotName() << "', scene '" << r.sceneName() << "', "
     << (r.seeded() ? "seed " + std::to_string(r.seed()) : std::string("unseeded"))
     << ", vertex digest " << std::hex << digest << std::dec << "\n";
  os << "  vertices " << n << ", edges " << r.numEdges() << " (undirected, "
     << (r.edgeParams().rule == EdgeRule::kUnion ? "union" : "mutual") << " rule; "
     << b.planner.selected << " directed octant selections)\n";
  os << "  local planner: " << b.planner.candidates << " candidates (nearest "
     << r.edgeParams().max_candidates << " within eps_max), " << b.planner.passed
     << " met (8) unpruned\n";
  os << "  gamma_phi  vertices    evaluated  acceptance   time[s]   cpu[s]\n";
  for (std::size_t s = 0; s < r.stages().size(); ++s) {
    const auto& st = r.stages()[s];
    if (isGoalStage(st)) {
      os << "       goal";
    } else {
      std::snprintf(buf, sizeof buf, "  %9.2f", st.gamma);
      os << buf;
    }
    std::snprintf(buf, sizeof buf, " %9llu %12llu %10.3f%% %9.2f %8.2f\n",
                  static_cast<unsigned long long>(per_stage[s]),
                  static_cast<unsigned long long>(st.evaluated), 100 * st.acceptance(), st.wall_s,
                  st.cpu_s);
    os << buf;
  }
  os << "  degree histogram (degree: vertices):";
  for (std::size_t d = 0; d < hist.size(); ++d) {
    if (hist[d]) os << " " << d << ":" << hist[d];
  }
  os << "\n  connected components " << num_comp << " (largest " << largest << ", isolated "
     << singletons << ")\n";
  std::snprintf(buf, sizeof buf,
                "  build: sampling %.1f s, centre lines %.1f s, local planning %.1f s, total "
                "%.1f s on %u threads x %u ranks\n",
                b.sampling_s, b.centreline_s, b.edges_s, b.total_s, b.threads, b.ranks);
  os << buf;
  return os.str();
}

}  // namespace ctr::roadmap
