# Fuzzing (docs/safety.md, README "Fuzzing"). One harness per input from outside:
# tests/fuzz/<name>_fuzz.cpp defines LLVMFuzzerTestOneInput; corpus/<name>/ holds its seeds
# (made by fuzz_make_corpus from the project's own writers and files), regressions/<name>/ the
# inputs of crashes found and fixed.
#  - Every build: fuzz_replay_<name> runs the harness over its corpus and regressions without
#    libFuzzer (CTest, labels sanitize and fuzz: also under ASan+UBSan in CI).
#  - CTR_BUILD_FUZZ=ON (preset `fuzz`, clang-14 with -fsanitize=fuzzer-no-link,address,undefined
#    on the libraries): <name>_fuzz, libFuzzer executables; target `fuzz_all` builds them all.
option(CTR_BUILD_FUZZ "Build the libFuzzer harnesses (clang; see the fuzz preset)" OFF)

add_custom_target(fuzz_all)
set(CTR_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
find_path(CTR_FUZZ_XXHASH_INCLUDE_DIR xxhash.h)
find_library(CTR_FUZZ_XXHASH_LIBRARY xxhash)

# ctr_fuzz(<name> <dep>...): the harness, if every dependency target exists.
function(ctr_fuzz name)
  foreach(dep IN LISTS ARGN)
    if(NOT TARGET ${dep})
      return()
    endif()
  endforeach()
  set(src ${CTR_FUZZ_DIR}/${name}_fuzz.cpp)
  add_executable(fuzz_replay_${name} ${src} ${CTR_FUZZ_DIR}/replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${ARGN} ${CTR_FUZZ_XXHASH_LIBRARY})
  target_include_directories(fuzz_replay_${name} PRIVATE ${CTR_FUZZ_DIR} ${CTR_FUZZ_XXHASH_INCLUDE_DIR})
  ctr_target_defaults(fuzz_replay_${name})
  add_test(NAME fuzz_replay_${name}
           COMMAND fuzz_replay_${name} ${CTR_FUZZ_DIR}/corpus/${name}
                   ${CTR_FUZZ_DIR}/regressions/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS "sanitize;fuzz" TIMEOUT 300
                       ENVIRONMENT "CTR_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  set_property(GLOBAL APPEND PROPERTY CTR_TESTS_sanitize fuzz_replay_${name})
  if(CTR_BUILD_FUZZ)
    add_executable(${name}_fuzz ${src})
    target_link_libraries(${name}_fuzz PRIVATE ${ARGN} ${CTR_FUZZ_XXHASH_LIBRARY})
    target_include_directories(${name}_fuzz PRIVATE ${CTR_FUZZ_DIR} ${CTR_FUZZ_XXHASH_INCLUDE_DIR})
    ctr_target_defaults(${name}_fuzz)
    target_compile_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all ${name}_fuzz)
  endif()
endfunction()

ctr_fuzz(robot_yaml ctr_config)
ctr_fuzz(scene_yaml ctr_scene ctr_anatomy)
ctr_fuzz(haptics_yaml ctr_haptics)
ctr_fuzz(mesh ctr_anatomy)
ctr_fuzz(roadmap ctr_roadmap)
ctr_fuzz(journal ctr_roadmap)
ctr_fuzz(session_log ctr_haptics ctr_session)
ctr_fuzz(wire ctr_haptics)
ctr_fuzz(device_command ctr_haptics)

# The seed corpora's generator (run by hand: fuzz_make_corpus <tests/fuzz/corpus>).
if(TARGET ctr_roadmap AND TARGET ctr_haptics AND TARGET ctr_anatomy AND TARGET ctr_session)
  add_executable(fuzz_make_corpus ${CTR_FUZZ_DIR}/make_corpus.cpp)
  # matio: the MAT-file seeds of the mesh corpus (written with tests/anatomy/mat_writer.h).
  target_link_libraries(fuzz_make_corpus PRIVATE ctr_roadmap ctr_haptics ctr_anatomy ctr_session
                                                 PkgConfig::CTR_MATIO)
  ctr_target_defaults(fuzz_make_corpus)
endif()
