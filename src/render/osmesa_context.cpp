// The off-screen GL context: OSMesa (Mesa's llvmpipe here), OpenGL 3.3 core, no display. The
// renderer draws into its own framebuffer object, so OSMesa's buffer is a token 1x1 one.
#include <GL/osmesa.h>

#include <array>
#include <cstdint>

#include "gl_context.h"

namespace ctr::render {
namespace {

class OffscreenContext final : public GlContext {
 public:
  explicit OffscreenContext(OSMesaContext ctx) : ctx_(ctx) {}
  ~OffscreenContext() override { OSMesaDestroyContext(ctx_); }
  bool makeCurrent() override {
    return OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1) == GL_TRUE;
  }
  GlGetProc getProc() const override {
    return [](const char* name) -> GlProc { return OSMesaGetProcAddress(name); };
  }
  const char* kind() const override { return "OSMesa"; }

 private:
  OSMesaContext ctx_;
  std::array<std::uint8_t, 4> buffer_{};
};

}  // namespace

std::unique_ptr<GlContext> createOffscreenContext(std::string* why) {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,  // the renderer's framebuffer object has its own depth buffer
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) {
    if (why) *why = "OSMesaCreateContextAttribs: no OpenGL 3.3 core context";
    return nullptr;
  }
  auto c = std::make_unique<OffscreenContext>(ctx);
  if (!c->makeCurrent()) {
    if (why) *why = "OSMesaMakeCurrent failed";
    return nullptr;
  }
  return c;
}

}  // namespace ctr::render
