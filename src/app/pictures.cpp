// Picture options of `render` and `replay` (pictures.h).
#include "pictures.h"

#include <cstdio>

#include <CLI/CLI.hpp>

#include "command_registry.h"

namespace ctr::app {

void addPictureOptions(CLI::App* sub, PictureOptions& o) {
  sub->add_option("--camera", o.camera, "overview | tip | endoscope")->capture_default_str();
  sub->add_option("--size", o.size, "picture size WxH [px]")->capture_default_str();
  sub->add_option("--samples", o.samples,
                  "MSAA samples, 0 (none) or 4 (default: 4 for PNGs, 0 for videos)");
  sub->add_flag("--no-overlay", o.no_overlay, "no text overlay");
}

render::CameraKind cameraKind(const PictureOptions& o) {
  render::CameraKind k{};
  if (!render::parseCamera(o.camera, &k)) {
    throw UsageError{"--camera: expected overview, tip or endoscope, got '" + o.camera + "'"};
  }
  return k;
}

render::RendererOptions rendererOptions(const PictureOptions& o, bool video) {
  render::RendererOptions r;
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 ||
      h > 8192) {
    throw UsageError{"--size: expected WxH with 16..8192 px per side, got '" + o.size + "'"};
  }
  if (o.samples < -1 || o.samples > 16) throw UsageError{"--samples: expected 0..16"};
  r.width = w;
  r.height = h;
  r.samples = o.samples >= 0 ? o.samples : (video ? 0 : 4);
  r.overlay = !o.no_overlay;
  cameraKind(o);  // checked here too, so that bad flags fail before any work
  return r;
}

std::unique_ptr<render::Renderer> makeRenderer(const render::RendererOptions& o) {
  try {
    return std::make_unique<render::Renderer>(o);
  } catch (const render::RenderUnavailable& e) {
    throw std::runtime_error(std::string("no off-screen OpenGL 3.3 (OSMesa): ") + e.what());
  }
}

}  // namespace ctr::app
