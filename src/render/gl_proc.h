#pragma once
// The getProcAddress signature, free of GL headers (osmesa.h's gl.h and glcorearb.h must not
// meet in one file).

namespace ctr::render {
/// A function pointer from a context's getProcAddress.
using GlProc = void (*)();
using GlGetProc = GlProc (*)(const char* name);
}  // namespace ctr::render
