// Asset lookup, first found wins: $CTR_ASSETS_DIR ("embedded": the embedded copy only); the
// installed copy relative to the executable (<bindir>/../share/ctrguide/assets); the embedded
// copy. No path of the source or build tree is compiled in: a build-tree binary uses the copy
// embedded when it was built (an edited shader re-embeds on the next build, or is read at once
// with CTR_ASSETS_DIR=assets).
#include "ctr/render/assets.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "assets_embedded.h"

namespace ctr::render {
namespace {

bool readFile(const std::string& path, std::string* text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *text = s.str();
  return true;
}

std::string executableDir() {
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return {};
  std::string p(buf.data(), static_cast<std::size_t>(n));
  const std::size_t slash = p.rfind('/');
  return slash == std::string::npos ? std::string() : p.substr(0, slash);
}

}  // namespace

AssetText embeddedAsset(const std::string& relative) {
  for (const detail::EmbeddedAsset* a = detail::kEmbeddedAssets; a->path; ++a) {
    if (relative == a->path) return {a->text, "<embedded>"};
  }
  return {};
}

AssetText loadAsset(const std::string& relative) {
  std::vector<std::string> dirs;
  const char* env = std::getenv("CTR_ASSETS_DIR");
  const bool embedded_only = env && std::string(env) == "embedded";
  if (env && *env && !embedded_only) dirs.emplace_back(env);
  const std::string exe = executableDir();
  if (!exe.empty() && !embedded_only) dirs.push_back(exe + "/" CTR_DATA_FROM_BINDIR "/assets");
  AssetText a;
  for (const std::string& d : dirs) {
    const std::string path = d + "/" + relative;
    if (readFile(path, &a.text)) {
      a.origin = path;
      return a;
    }
  }
  a = embeddedAsset(relative);
  if (a.origin.empty()) {
    throw std::runtime_error("render asset '" + relative +
                             "' not found (CTR_ASSETS_DIR, the installed share/ctrguide/assets) "
                             "and not embedded");
  }
  return a;
}

}  // namespace ctr::render
