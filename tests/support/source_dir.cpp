#include "source_dir.h"

#include <cstdlib>

namespace ctr::test_support {
const char* sourceDir() {
  const char* env = std::getenv("CTR_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : CTR_TEST_SOURCE_DIR;
}
}  // namespace ctr::test_support
