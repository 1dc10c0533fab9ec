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

/// A file path in the test temp directory that no other test process shares: ctest runs the
/// discovered tests of one binary as parallel processes, so a fixed name such as
/// TempDir()/x.yaml is written by two tests at once (CI saw one test read the other's file).
inline std::string uniqueTempPath(const std::string& name) {
  const char* base = std::getenv("TMPDIR");
  return std::string(base ? base : "/tmp") + "/ctr_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace ctr::test_support
