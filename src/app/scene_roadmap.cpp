#include "scene_roadmap.h"

#include <fstream>
#include <stdexcept>

#include "command_registry.h"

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

std::shared_ptr<const roadmap::Roadmap> openRoadmapFor(const scene::Scene& s,
                                                       const std::string& path) {
  try {
    return roadmap::Roadmap::open(path, {s.robot->hash(), s.anatomy->hash(), s.hash},
                                  {/*verify=*/false});
  } catch (const roadmap::RoadmapFileError& e) {
    throw UsageError{e.what()};
  }
}

}  // namespace ctr::app
