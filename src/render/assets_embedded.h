#pragma once
// The assets embedded at build time (generated embedded_assets.cpp): {relative path, text},
// ended by {nullptr, nullptr}.

namespace ctr::render::detail {
struct EmbeddedAsset {
  const char* path;
  const char* text;
};
extern const EmbeddedAsset kEmbeddedAssets[];
}  // namespace ctr::render::detail
