#pragma once
// A fresh temporary directory for a test: TMPDIR (or /tmp)/ctr_<module>_<tag>_XXXXXX, left in
// place for debugging (the caller may remove it).
#include <unistd.h>

#include <cstdlib>
#include <string>

namespace ctr::test_support {

inline std::string tempDir(const std::string& module, const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base ? base : "/tmp") + "/ctr_" + module + "_" + tag + "_XXXXXX";
  char* d = mkdtemp(tmpl.data());
  return d ? std::string(d) : std::string("/tmp");
}

}  // namespace ctr::test_support
