#pragma once
// `ctrguide roadmap prune`: a roadmap reduced to its largest connected component. Vertices
// outside it can never be on a guidance path from inside it (isolated samples of a sparse
// elongated stage are most of a roadmap's vertices), so the pruned file plans the same paths
// inside that component, in a fraction of the memory; the tests ship one as a fixture.

#include <cstdint>
#include <string>

#include "ctr/roadmap/roadmap.h"

namespace ctr::roadmap {

struct PruneStats {
  std::size_t vertices_in = 0, vertices_out = 0;
  std::uint64_t edges_in = 0, edges_out = 0;
};

/// Writes (atomically) the largest connected component of `in` to out_path: the same identity
/// hashes, schedule and edge parameters; vertices renumbered in their original order.
PruneStats writeLargestComponent(const Roadmap& in, const std::string& out_path);

}  // namespace ctr::roadmap
