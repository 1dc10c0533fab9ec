#pragma once
// Shared by the libFuzzer harnesses (tests/fuzz/<name>_fuzz.cpp): most parsers under test read
// files, so the input is written to one per-process temporary file first.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace ctr::fuzz {

/// Writes data to /tmp/ctr_fuzz_<pid><suffix> (reused every run) and returns the path.
inline std::string writeTemp(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path =
      std::string(dir ? dir : "/tmp") + "/ctr_fuzz_" + std::to_string(::getpid()) + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace ctr::fuzz
