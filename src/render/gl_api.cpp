#include "gl_api.h"

namespace ctr::render {

std::string loadGl(GlApi& api, GlGetProc get_proc) {
  std::string missing;
#define CTR_GL_LOAD(type, name)                            \
  api.name = reinterpret_cast<type>(get_proc("gl" #name)); \
  if (!api.name) missing += (missing.empty() ? "gl" : " gl") + std::string(#name);
  CTR_GL_FUNCTIONS(CTR_GL_LOAD)
#undef CTR_GL_LOAD
  return missing;
}

}  // namespace ctr::render
