#include "ctr/roadmap/prune.h"

#include <algorithm>
#include <limits>

#include "ctr/roadmap/local_planner.h"

namespace ctr::roadmap {

PruneStats writeLargestComponent(const Roadmap& in, const std::string& out_path) {
  PruneStats st;
  const std::size_t n = in.numVertices();
  st.vertices_in = n;
  st.edges_in = in.numEdges();
  std::uint32_t num_comp = 0;
  const auto label = componentLabels(n, in.csrOffsets(), in.csrNeighbours(), &num_comp);
  std::vector<std::size_t> size(num_comp, 0);
  for (std::uint32_t l : label) ++size[l];
  const auto largest =
      num_comp
          ? static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin())
          : 0u;
  constexpr std::uint32_t kOut = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> new_id(n, kOut);
  VertexSet vs;
  vs.dims = in.dims();
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (label[i] != largest) continue;
    new_id[i] = next++;
    VertexRecord v;
    for (int k = 0; k < vs.dims.num_sections; ++k) v.phi[k] = in.phi(i)[k];
    for (int k = 0; k < vs.dims.num_tubes; ++k) {
      v.alpha_tip[k] = in.alphaTip(i)[k];
      v.alpha_base[k] = in.alphaBase(i)[k];
    }
    for (int k = 0; k < 3; ++k) v.tip[k] = in.tip(i)[k];
    v.d_col = in.dCol(i);
    v.d_sta = in.dSta(i);
    v.stage = in.stage(i);
    vs.append(v);
  }
  CsrGraph g;
  g.offsets.push_back(0);
  for (std::size_t i = 0; i < n; ++i) {
    if (new_id[i] == kOut) continue;
    const Roadmap::Neighbours nb = in.neighbours(i);
    for (std::size_t j = 0; j < nb.size; ++j) {
      g.neighbours.push_back(new_id[nb.ids[j]]);  // same component: never kOut
      g.weights.push_back(nb.weights[j]);
    }
    g.offsets.push_back(g.neighbours.size());
  }
  RoadmapContents c;
  c.robot_hash = in.robotHash();
  c.anatomy_hash = in.anatomyHash();
  c.scene_hash = in.sceneHash();
  c.robot_name = in.robotName();
  c.scene_name = in.sceneName();
  c.random.seeded = in.seeded();
  c.random.seed = in.seed();
  c.edge_params = in.edgeParams();
  c.centreline_step = in.centrelineStep();
  // Stage statistics stay those of the build (evaluated, times), with `accepted` the vertices
  // of that stage that were kept.
  c.stages = in.stages();
  for (auto& stage : c.stages) stage.accepted = 0;
  for (std::size_t i = 0; i < vs.size(); ++i) {
    if (vs.stage[i] < c.stages.size()) ++c.stages[vs.stage[i]].accepted;
  }
  c.vertices = &vs;
  c.graph = &g;
  c.info = in.buildInfo();
  writeRoadmap(out_path, c);
  st.vertices_out = vs.size();
  st.edges_out = g.numEdges();
  return st;
}

}  // namespace ctr::roadmap
