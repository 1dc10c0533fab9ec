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

/// uniqueTempPath(name) that a death test's re-executed child shares with its parent: gtest's
/// "threadsafe" style runs the test body again in a fresh process (another pid, so another
/// uniqueTempPath), and the parent passes its path down in the environment variable `var`.
inline std::string pathSharedWithChild(const char* var, const std::string& name) {
  const char* given = std::getenv(var);
  const std::string p = given ? std::string(given) : uniqueTempPath(name);
  ::setenv(var, p.c_str(), 1);
  return p;
}

}  // namespace ctr::test_support
