// The GLFW context: a window with OpenGL 3.3 core (forward compatible), entry points from
// glfwGetProcAddress. Under Xvfb, Mesa's llvmpipe through GLX.
#include "glfw_context.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace ctr::render {
namespace {

std::string& lastGlfwError() {
  static std::string e;
  return e;
}

void onGlfwError(int code, const char* text) {
  lastGlfwError() = "GLFW error " + std::to_string(code) + ": " + (text ? text : "?");
}

}  // namespace

GlfwContext::~GlfwContext() {
  if (window_) glfwDestroyWindow(window_);
}

bool GlfwContext::makeCurrent() {
  if (glfwGetCurrentContext() != window_) glfwMakeContextCurrent(window_);
  return glfwGetCurrentContext() == window_;
}

GlGetProc GlfwContext::getProc() const {
  return [](const char* name) -> GlProc { return glfwGetProcAddress(name); };
}

std::unique_ptr<GlfwContext> createWindowContext(int w, int h, const char* title,
                                                 std::string* why) {
  glfwSetErrorCallback(onGlfwError);
  if (!glfwInit()) {
    if (why) *why = "no display for a window (glfwInit): " + lastGlfwError();
    return nullptr;
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
  GLFWwindow* win = glfwCreateWindow(w, h, title, nullptr, nullptr);
  if (!win) {
    if (why) *why = "no OpenGL 3.3 core context for a window (GLX): " + lastGlfwError();
    return nullptr;
  }
  glfwMakeContextCurrent(win);
  glfwSwapInterval(0);  // the window paces itself; no wait on the display
  return std::make_unique<GlfwContext>(win);
}

}  // namespace ctr::render
