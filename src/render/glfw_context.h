#pragma once
// The window's GL context (GLFW, OpenGL 3.3 core, forward compatible): the same GlContext the
// renderer draws with off-screen, so the window runs the renderer's one code path. GLFW stays
// inside ctr_render (this header names only an opaque GLFWwindow).

#include <memory>
#include <string>

#include "gl_context.h"

struct GLFWwindow;

namespace ctr::render {

class GlfwContext final : public GlContext {
 public:
  explicit GlfwContext(GLFWwindow* window) : window_(window) {}
  ~GlfwContext() override;
  bool makeCurrent() override;
  GlGetProc getProc() const override;
  const char* kind() const override { return "GLFW"; }
  GLFWwindow* window() const { return window_; }

 private:
  GLFWwindow* window_;
};

/// Initialises GLFW (once per process) and opens a visible window of w x h with an OpenGL 3.3
/// core context, current on the calling thread (the main thread: GLFW's rule). nullptr and *why
/// when there is no display or no such context (GLX).
std::unique_ptr<GlfwContext> createWindowContext(int w, int h, const char* title, std::string* why);

}  // namespace ctr::render
