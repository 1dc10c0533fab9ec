#pragma once
// The renderer (APP.md 5): one OpenGL 3.3 core code path that draws a render::Frame, off-screen
// through OSMesa (no display needed; this header) and, later, into a GLFW window. It owns its GL
// context and the GPU copies of the scene's meshes (uploaded once per anatomy). Not thread
// safe: one renderer per thread (a GL context is current on one thread).

#include <memory>
#include <stdexcept>
#include <string>

#include "ctr/render/frame.h"
#include "ctr/render/image.h"

namespace ctr::render {

/// No GL context could be made (OSMesa missing, no 3.3 core profile) or a shader failed: the
/// message says which. Tests skip on it only when the context itself is missing.
class RenderUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RendererOptions {
  int width = 1280, height = 720;  ///< picture size [px]
  int samples = 4;                 ///< MSAA samples (0: none; capped at GL_MAX_SAMPLES)
  /// Cluster the anatomy's vertices on a grid this fine before upload [m] (0: the meshes as
  /// they are). docs/render.md: how much it changes the pictures and what it saves.
  double decimate_cell = 0;
  bool overlay = true;  ///< draw Frame::overlay
  /// A camera that did not move since the last frame reuses the drawn static layer (background,
  /// anatomy) and redraws only what moves and the walls over it: the same pixels, less fill.
  bool cache_static = true;
};

class GlContext;  // src/render/gl_context.h (private to the module)

class Renderer {
 public:
  /// An off-screen renderer (OSMesa, OpenGL 3.3 core). Throws RenderUnavailable.
  explicit Renderer(const RendererOptions& options = {});
  /// The same renderer on a given context (the window's GLFW one, inside ctr_render).
  Renderer(std::unique_ptr<GlContext> context, const RendererOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws a frame and reads it back (width x height RGBA, rows top first).
  Image render(const Frame& frame);
  /// The same into a caller-owned image (reuses its storage: no allocation after the first).
  void render(const Frame& frame, Image& out);
  /// Draws a frame and copies it 1:1 into the context's default framebuffer (the window's back
  /// buffer) with its bottom left corner at (x, y) [px from the bottom left]; no read-back.
  void present(const Frame& frame, int x, int y);
  /// Clears the default framebuffer's width x height to the background colour.
  void clearDefaultFramebuffer(int width, int height);
  /// Reads a rectangle of the default framebuffer's back buffer (rows top first): what a
  /// window shows there before it swaps.
  void readDefaultFramebuffer(int x, int y, int width, int height, Image& out);
  /// New picture size (the next render uses it).
  void resize(int width, int height);
  const RendererOptions& options() const;
  /// GL_RENDERER and GL_VERSION of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& glInfo() const;
  /// Triangles of the anatomy as uploaded (after decimation), 0 before the first frame.
  long anatomyTriangles() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Whether an off-screen context can be made here; *why gets the reason when not.
bool offscreenAvailable(std::string* why = nullptr);

}  // namespace ctr::render
