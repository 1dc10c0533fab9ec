#pragma once
// Where the tests find the project's files. Every test target is compiled with
// `-include tests/support/source_dir.h -DCTR_SOURCE_DIR=::ctr::test_support::sourceDir()`
// (cmake/CtrModule.cmake), so no absolute path of the checkout is compiled into a test object:
// a fresh clone in another folder hits the compiler cache of an earlier build (docs/benchmarks.md,
// CI time). The one object that knows the path is source_dir.cpp.
namespace ctr::test_support {
/// $CTR_SOURCE_DIR when set (ctest sets it for every test), else the source tree the tests were
/// configured from.
const char* sourceDir();
}  // namespace ctr::test_support
