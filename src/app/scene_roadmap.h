#pragma once
// The app's shared first steps of the commands that work on a scene and a roadmap built for it
// (`scene check`, `plan`): the scene (embedded default or a file) and the roadmap, opened with
// the scene's identity hashes. Bad input becomes UsageError (exit 2). Not a library API.

#include <memory>
#include <string>

#include "ctr/roadmap/roadmap.h"
#include "ctr/scene/scene.h"

namespace ctr::app {

/// A missing roadmap file is refused before the (seconds-long) scene generation; then the
/// scene (empty path: the embedded default). roadmap_path may be empty (no check).
scene::Scene loadSceneFor(const std::string& scene_path, const std::string& roadmap_path);

/// Opens a roadmap that must belong to the scene (verify: full verification of the file, else
/// the fast open). Its errors stay roadmap::RoadmapFileError (the cache rebuilds on them).
std::shared_ptr<const roadmap::Roadmap> openRoadmapOf(const scene::Scene& s,
                                                      const std::string& path, bool verify);

/// openRoadmapOf without full verification, its errors as UsageError (exit 2).
std::shared_ptr<const roadmap::Roadmap> openRoadmapFor(const scene::Scene& s,
                                                       const std::string& path);

}  // namespace ctr::app
