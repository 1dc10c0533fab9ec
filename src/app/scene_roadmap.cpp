#include "scene_roadmap.h"

#include <fstream>
#include <stdexcept>

#include "command_registry.h"
#include "ctr/roadmap/scene_evaluator.h"

namespace ctr::app {

scene::Scene loadSceneFor(const std::string& scene_path, const std::string& roadmap_path) {
  if (!roadmap_path.empty() && !std::ifstream(roadmap_path)) {
    throw UsageError{roadmap_path + ": cannot open roadmap file"};
  }
  try {
    return scene_path.empty() ? scene::defaultScene() : scene::loadScene(scene_path);
  } catch (const std::runtime_error& e) {
    throw UsageError{e.what()};
  }
}

std::shared_ptr<const roadmap::Roadmap> openRoadmapOf(const scene::Scene& s,
                                                      const std::string& path, bool verify) {
  roadmap::OpenOptions o;
  o.verify = verify;
  return roadmap::Roadmap::open(path, roadmap::sceneIdentity(s), o);
}

std::shared_ptr<const roadmap::Roadmap> openRoadmapFor(const scene::Scene& s,
                                                       const std::string& path) {
  try {
    return openRoadmapOf(s, path, /*verify=*/false);
  } catch (const roadmap::RoadmapFileError& e) {
    throw UsageError{e.what()};
  }
}

}  // namespace ctr::app
