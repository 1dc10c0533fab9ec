# Scene tests (default scene, config/scenes files, validation, acceptance rate).
add_library(ctr_scene_test_acceptance STATIC acceptance.cpp)
target_link_libraries(ctr_scene_test_acceptance PUBLIC ctr_scene)
ctr_target_defaults(ctr_scene_test_acceptance)
ctr_add_test(scene_test SOURCES scene_test.cpp DEPS ctr_scene_test_acceptance LABELS sanitize)
if(TARGET ctrguide)
  add_test(NAME scene_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:ctrguide>
                                  ${PROJECT_SOURCE_DIR})
  set_tests_properties(scene_cli PROPERTIES LABELS "sanitize" TIMEOUT 120)
endif()
