// Meshes through the project's loader (assimp + our checks; matio for MAT files) and, when one
// loads, the anatomy build. The first byte picks the format: STL (ASCII or binary), OBJ, PLY or
// a MAT file, v5 (mode 3: the struct FV; mode 7: no variable name, the file's only face-vertex
// struct).
#include <cstdint>
#include <stdexcept>

#include "ctr/anatomy/anatomy.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 64 * 1024) return 0;
  static const char* kExt[] = {".stl", ".obj", ".ply", ".mat"};
  ctr::anatomy::MeshFile f;
  f.path = ctr::fuzz::writeTemp(data + 1, size - 1, kExt[data[0] & 3]);
  f.units = ctr::anatomy::LengthUnit::kMillimetre;
  if ((data[0] & 3) == 3) {
    // MAT v7.3 (HDF5) is refused by its header (the HDF5 library hung on a damaged file found
    // here), so every accepted form is fuzzed (docs/anatomy.md).
    if ((data[0] & 4) == 0) f.variable = "FV";
  }
  try {
    ctr::anatomy::TriangleMesh m = ctr::anatomy::loadMeshFile(f);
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
