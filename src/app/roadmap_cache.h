#pragma once
// A roadmap of a scene built on first use and kept in a cache directory (`ctrguide demo`): the
// scene's largest connected component, as `roadmap build` + `roadmap prune` make it, named by
// the scene's identity hash, the vertex count and the seed, so that a changed scene or robot
// never reuses a stale file. An interrupted build resumes from its journal. App-only (prints
// the build's progress on stderr).

#include <cstdint>
#include <memory>
#include <string>

#include "ctr/roadmap/roadmap.h"
#include "ctr/scene/scene.h"

namespace ctr::app {

struct RoadmapCacheRequest {
  std::string cache_dir = "out/cache";
  std::uint64_t vertices = 200000;
  std::uint64_t seed = 11;
  bool quiet = false;
};

struct CachedRoadmap {
  std::string path;
  std::shared_ptr<const roadmap::Roadmap> roadmap;
  bool built = false;  ///< false: found in the cache
  double build_s = 0;  ///< wall time of the build and prune (0 when cached)
  std::size_t vertices_sampled = 0, vertices_kept = 0;
};

/// The cache file's name for this scene and request (no I/O).
std::string cachedRoadmapPath(const scene::Scene& s, const RoadmapCacheRequest& r);

/// Opens the cached roadmap of s, or builds, prunes and caches it. Throws std::runtime_error
/// when the build fails or is interrupted (the journal stays: the next call resumes).
CachedRoadmap cachedRoadmap(const scene::Scene& s, const RoadmapCacheRequest& r);

}  // namespace ctr::app
