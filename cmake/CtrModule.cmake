# Shared build settings for every CTRGuide target.
# ctr_target_defaults(<target>): warnings (errors when CTR_WARNINGS_AS_ERRORS), sanitizers.
function(ctr_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(CTR_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(CTR_SANITIZER STREQUAL "address")
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  elseif(CTR_SANITIZER STREQUAL "thread")
    target_compile_options(${target} PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()

# ctr_add_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Defines the library ctr_<name> (alias ctr::<name>) with include/ as its public include dir.
function(ctr_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(ctr_${name} STATIC ${M_SOURCES})
  add_library(ctr::${name} ALIAS ctr_${name})
  target_include_directories(ctr_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ctr_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  set_target_properties(ctr_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  ctr_target_defaults(ctr_${name})
endfunction()

# ctr_use_test_source_dir(<target>): CTR_SOURCE_DIR in the target's sources is a call of
# ctr::test_support::sourceDir() (tests/support/source_dir.h), not a string of this checkout's
# path, so that the target's objects are the same in every clone (ccache hits across folders).
function(ctr_use_test_source_dir target)
  if(NOT TARGET ctr_test_source_dir)
    add_library(ctr_test_source_dir STATIC ${PROJECT_SOURCE_DIR}/tests/support/source_dir.cpp)
    target_compile_definitions(ctr_test_source_dir PRIVATE
                               CTR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    ctr_target_defaults(ctr_test_source_dir)
  endif()
  target_link_libraries(${target} PRIVATE ctr_test_source_dir)
  target_compile_options(${target} PRIVATE -include
                                           ${PROJECT_SOURCE_DIR}/tests/support/source_dir.h)
  target_compile_definitions(${target} PRIVATE
                             "CTR_SOURCE_DIR=::ctr::test_support::sourceDir()")
endfunction()

# ctr_add_test(<name> SOURCES ... DEPS ... [LABELS ...] [COST seconds] [ONE_PROCESS_SANITIZED]):
# one GoogleTest executable registered with CTest, each of its tests a CTest test of its own.
# COST (each of its tests' wall time, the larger of release and ASan, measured) orders
# `ctest -j`: the longest tests start first, so that on a fresh clone (no CTestCostData yet) no
# long test starts last and keeps one core idle. ONE_PROCESS_SANITIZED: in a sanitizer build the
# executable is one CTest test instead (all its tests in one process), for executables whose
# tests each generate the same scene: the per-process anatomy cache then generates it once
# instead of once per test, the slowest thing under ASan (docs/benchmarks.md "CI time"). Release
# keeps one process per test.
function(ctr_add_test name)
  cmake_parse_arguments(T "ONE_PROCESS_SANITIZED" "COST" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  ctr_use_test_source_dir(${name})
  ctr_target_defaults(${name})
  # One label string: gtest_discover_tests splits a list of labels into property names (only
  # the first label reached CTest). The presets select by regex (ctest -L sanitize / threads),
  # which a joined "sanitize+threads" matches both ways.
  # An empty LABELS value would vanish from the argument list and make ENVIRONMENT the label
  # (and drop the environment), so a test without labels passes no LABELS property.
  string(REPLACE ";" "+" labels "${T_LABELS}")
  set(props ENVIRONMENT "CTR_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  if(labels)
    list(APPEND props LABELS "${labels}")
  endif()
  if(T_COST)
    list(APPEND props COST ${T_COST})
  endif()
  if(T_ONE_PROCESS_SANITIZED AND CTR_SANITIZER)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES ${props})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
  endif()
  # Sanitizer presets build only the tests that run under them (tests_sanitize, tests_threads).
  foreach(label IN LISTS T_LABELS)
    set_property(GLOBAL APPEND PROPERTY CTR_TESTS_${label} ${name})
  endforeach()
endfunction()

# ctr_label_test_targets(): one build target per test label, tests_<label>, that builds the test
# executables carrying that label (called once at the end of the root CMakeLists).
function(ctr_label_test_targets)
  foreach(label sanitize threads)
    get_property(tests GLOBAL PROPERTY CTR_TESTS_${label})
    add_custom_target(tests_${label})
    if(tests)
      add_dependencies(tests_${label} ${tests})
    endif()
  endforeach()
endfunction()
