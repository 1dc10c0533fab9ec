cmake_minimum_required(VERSION 3.22)
project(CTRGuide VERSION 0.1.0 LANGUAGES CXX)

# CTRGuide: safe guidance of unstable concentric tube robots (see docs/architecture.md).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CTR_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
option(CTR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CTR_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CTR_WITH_MPI "Build the MPI roadmap builder (ctrguide-mpi)" ON)
set(CTR_SANITIZER "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread'")
option(CTR_CCACHE "Compile through ccache when it is installed (docs/benchmarks.md: CI time)" ON)

# A compiler cache shared by every clone on this machine: paths under the source tree are
# rewritten relative (CCACHE_BASEDIR) and the working directory is not hashed, so a fresh clone
# in another folder hits the objects of an earlier build with the same flags.
if(CTR_CCACHE)
  find_program(CTR_CCACHE_PROGRAM ccache)
  if(CTR_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}
        CCACHE_NOHASHDIR=1 CCACHE_SLOPPINESS=pch_defines,time_macros ${CTR_CCACHE_PROGRAM})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CtrModule)

# Install layout (cmake --install BUILD --prefix P): executables in P/bin, the project's data in
# P/share/ctrguide/{config,assets}. An installed ctrguide finds its data relative to its own
# directory (CTR_DATA_FROM_BINDIR, "../share/ctrguide" by default), so the prefix may move; it
# never reads the source tree (robot, scene and haptics defaults and the shaders are embedded).
include(GNUInstallDirs)
set(CTR_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/ctrguide)
file(RELATIVE_PATH CTR_DATA_FROM_BINDIR /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${CTR_INSTALL_DATADIR})

# Third-party packages, all from Debian 12 (scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

if(CTR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Modules, in dependency order. Each has src/<module>/CMakeLists.txt defining ctr_<module>.
# CTR_MODULES may be narrowed on the command line (-DCTR_MODULES="kinematics;config") to build
# a subset while other modules are being worked on.
set(CTR_MODULES kinematics config anatomy scene roadmap ik haptics planner session render study app CACHE STRING
    "Modules to build, in dependency order")
# core (header-only basics, include/ctr/core) lies under every module: always configured first,
# whatever CTR_MODULES lists (also in build directories that cached the list before it existed).
list(REMOVE_ITEM CTR_MODULES core)
list(PREPEND CTR_MODULES core)
foreach(m IN LISTS CTR_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()

if(CTR_BUILD_TESTS)
  foreach(m IN LISTS CTR_MODULES)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${m}/CMakeLists.txt)
      add_subdirectory(tests/${m})
    endif()
  endforeach()
  # Fuzz harnesses: replayed over their corpora in every build, libFuzzer with CTR_BUILD_FUZZ.
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
    add_subdirectory(tests/fuzz)
  endif()
endif()

if(CTR_BUILD_TESTS)
  ctr_label_test_targets()
endif()

if(CTR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# What `cmake --install` puts under the prefix (component "runtime"; tests and benchmarks are
# not installed). The SPL scenes are left out: their meshes are not part of the project and the
# files point at them by a path relative to the source tree (config/scenes/README.md).
foreach(exe ctrguide ctrguide-mpi)
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  endif()
endforeach()
install(DIRECTORY config/ DESTINATION ${CTR_INSTALL_DATADIR}/config COMPONENT runtime
        PATTERN "spl-*.yaml" EXCLUDE)
if(TARGET ctr_render)
  install(DIRECTORY assets/ DESTINATION ${CTR_INSTALL_DATADIR}/assets COMPONENT runtime)
endif()
