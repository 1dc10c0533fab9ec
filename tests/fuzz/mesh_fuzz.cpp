// Meshes through the project's loader (assimp + our checks) and, when one loads, the anatomy
// build. The first byte picks the format: STL (ASCII or binary), OBJ or PLY.
#include <cstdint>
#include <stdexcept>

#include "ctr/anatomy/anatomy.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 64 * 1024) return 0;
  static const char* kExt[] = {".stl", ".obj", ".ply", ".stl"};
  const std::string p = ctr::fuzz::writeTemp(data + 1, size - 1, kExt[data[0] & 3]);
  try {
    ctr::anatomy::TriangleMesh m = ctr::anatomy::loadMesh(p, ctr::anatomy::LengthUnit::kMillimetre);
    if (m.triangles.size() <= 500) {
      ctr::anatomy::AnatomyOptions o;
      o.lattice_step = 4e-3;  // coarse: a fuzz run must stay fast
      o.grid_step = 4e-3;
      std::vector<ctr::anatomy::MeshSpec> specs;
      specs.push_back({"fuzz", std::move(m), ctr::anatomy::MeshRole::kCavityWall});
      ctr::anatomy::Anatomy a(std::move(specs), o);
    }
  } catch (const std::exception&) {
  }
  return 0;
}
