# Scene tests (default scene, config/scenes files, validation, acceptance rate).
add_library(ctr_scene_test_acceptance STATIC acceptance.cpp)
target_link_libraries(ctr_scene_test_acceptance PUBLIC ctr_scene)
ctr_target_defaults(ctr_scene_test_acceptance)
ctr_add_test(scene_test SOURCES scene_test.cpp DEPS ctr_scene_test_acceptance LABELS sanitize COST 25
             ONE_PROCESS_SANITIZED)
if(TARGET ctrguide)
  add_test(NAME scene_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:ctrguide>
                                  ${PROJECT_SOURCE_DIR})
  # Five `check` runs generate the default scene (ventricle mesh, k-d tree, distance grid):
  # 2.7 s each in release, 18-25 s under ASan; the whole script took 83 s under ASan on a quiet
  # 2-core machine and over 120 s beside app_cli_table in `ctest -j 2` (CI, 2026-12-15).
  set_tests_properties(scene_cli PROPERTIES LABELS "sanitize" TIMEOUT 300 COST 84)
endif()
