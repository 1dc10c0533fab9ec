#pragma once
// Render assets (assets/ at the top of the source tree: shaders/*.vert|frag). Looked up at run
// time so that an edited shader needs no rebuild, and embedded at build time so that a binary
// runs from any directory.

#include <string>

namespace ctr::render {

/// Where an asset's text came from.
struct AssetText {
  std::string text;
  std::string origin;  ///< the file read, or "<embedded>"
};

/// The asset at `relative` (e.g. "shaders/mesh.vert"), from the first of: $CTR_ASSETS_DIR,
/// <executable>/../share/ctrguide/assets (installed), the copy embedded at build time
/// (CTR_ASSETS_DIR=embedded: that copy only). Throws std::runtime_error when none has it.
AssetText loadAsset(const std::string& relative);
/// The embedded copy only (empty origin when there is none).
AssetText embeddedAsset(const std::string& relative);

}  // namespace ctr::render
