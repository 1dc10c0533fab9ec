#include "roadmap_cache.h"

#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "ctr/core/stop.h"
#include "ctr/roadmap/command.h"
#include "ctr/roadmap/prune.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/roadmap/terminal.h"
#include "scene_roadmap.h"

namespace ctr::app {

std::string cachedRoadmapPath(const scene::Scene& s, const RoadmapCacheRequest& r) {
  char name[128];
  std::snprintf(name, sizeof name, "roadmap-%016" PRIx64 "-%" PRIu64 "-seed%" PRIu64 "-core.rmap",
                s.hash, r.vertices, r.seed);
  return (std::filesystem::path(r.cache_dir) / name).string();
}

CachedRoadmap cachedRoadmap(const scene::Scene& s, const RoadmapCacheRequest& r) {
  CachedRoadmap c;
  c.path = cachedRoadmapPath(s, r);
  std::error_code ec;
  if (std::filesystem::is_regular_file(c.path, ec)) {
    try {  // a file of another scene or a damaged one (full verification) is rebuilt, not used
      c.roadmap = openRoadmapOf(s, c.path, /*verify=*/true);
      c.vertices_kept = c.roadmap->numVertices();
      return c;
    } catch (const roadmap::RoadmapFileError& e) {
      std::fprintf(stderr, "roadmap cache: %s: %s; building it again\n", c.path.c_str(), e.what());
    }
  }
  std::filesystem::create_directories(r.cache_dir, ec);
  if (ec)
    throw std::runtime_error("cannot create the roadmap cache " + r.cache_dir + ": " +
                             ec.message());

  roadmap::BuildCliOptions o;
  o.out = c.path + ".full";
  o.vertices = r.vertices;
  o.seed = r.seed;
  o.quiet = r.quiet;
  // The scene already loaded (problemForScene would generate it again from its name).
  const roadmap::SamplingProblem problem = roadmap::sceneProblem(s);
  roadmap::BuildRequest q = roadmap::makeBuildRequest(o, roadmap::sceneBuildDefaults(s));
  roadmap::printBuildProgress(q, o.quiet);
  q.stop = core::stopOnSignals();
  if (!r.quiet) {
    std::fprintf(stderr,
                 "building the scene's roadmap (%" PRIu64 " vertices, seed %" PRIu64
                 ") on first use; cached as %s\n",
                 r.vertices, r.seed, c.path.c_str());
  }
  const auto t0 = std::chrono::steady_clock::now();
  const roadmap::BuildReport rep = roadmap::buildRoadmap(problem, q);
  if (!rep.complete) {
    throw std::runtime_error("roadmap build interrupted; the work done is kept in " +
                             roadmap::journalPath(o.out) + " and the next run resumes it");
  }
  const auto full = roadmap::Roadmap::open(o.out);
  const std::string tmp = c.path + ".tmp";
  const roadmap::PruneStats st = roadmap::writeLargestComponent(*full, tmp);
  std::filesystem::rename(tmp, c.path);  // the cache holds whole files only
  std::filesystem::remove(o.out, ec);
  c.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.built = true;
  c.vertices_sampled = st.vertices_in;
  c.vertices_kept = st.vertices_out;
  c.roadmap = openRoadmapFor(s, c.path);
  return c;
}

}  // namespace ctr::app
