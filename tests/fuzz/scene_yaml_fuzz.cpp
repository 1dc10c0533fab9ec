// Scene YAML: any text is a validated scene or an error naming file, line and key, never a
// crash. Mesh paths resolve against a directory holding one small cube ("cube.stl", 40 mm);
// inputs asking for a generated anatomy are skipped (seconds each: the generator is not the
// parser under test).
#include <sys/stat.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "ctr/anatomy/anatomy.h"
#include "ctr/scene/scene.h"
#include "fuzz_util.h"

namespace {
std::string meshDir() {
  static const std::string dir = [] {
    const std::string d = "/tmp/ctr_fuzz_scene_" + std::to_string(::getpid());
    ::mkdir(d.c_str(), 0755);
    ctr::anatomy::TriangleMesh m;
    const double h = 0.02;
    for (int i = 0; i < 8; ++i)
      m.vertices.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
    const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                          {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
    ctr::anatomy::writeStl(m, d + "/cube.stl");
    return d;
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16 * 1024) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("generat") != std::string::npos) return 0;
  try {
    ctr::scene::loadSceneText(text, "fuzz.yaml", meshDir());
  } catch (const std::exception&) {
  }
  return 0;
}
