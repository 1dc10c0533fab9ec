#pragma once
// A GL context the renderer draws with: off-screen (OSMesa, osmesa_context.cpp) or a window
// (GLFW, later). The renderer makes it current, loads its entry points through getProc and draws
// into its own framebuffer object; only presenting differs.

#include <memory>
#include <string>

#include "gl_proc.h"

namespace ctr::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Makes the context current on the calling thread; false when it cannot.
  virtual bool makeCurrent() = 0;
  /// The context's getProcAddress.
  virtual GlGetProc getProc() const = 0;
  /// What kind of context ("OSMesa", "GLFW").
  virtual const char* kind() const = 0;
};

/// An OSMesa context with the OpenGL 3.3 core profile; nullptr and *why when there is none.
std::unique_ptr<GlContext> createOffscreenContext(std::string* why);

}  // namespace ctr::render
