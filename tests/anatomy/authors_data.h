#pragma once
// Where the anatomy tests find the authors' ventriclesHC data: beside the checkout (../shared;
// GPL data, never copied into the project). Tests that use it skip when it is absent. Needs
// CTR_SOURCE_DIR (every ctr_add_test target has it).
#include <sys/stat.h>

#include <string>

namespace ctr::anatomy::test {

inline std::string authorsDataDir() {
  return std::string(CTR_SOURCE_DIR) + "/../shared/assets/anatomy/tro2015-ventriclesHC";
}

inline bool fileExists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace ctr::anatomy::test
