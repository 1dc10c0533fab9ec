# Scene tests (default scene, config/scenes files, validation, acceptance rate).
add_library(ctr_scene_test_acceptance STATIC acceptance.cpp)
target_link_libraries(ctr_scene_test_acceptance PUBLIC ctr_scene)
ctr_target_defaults(ctr_scene_test_acceptance)
ctr_add_test(scene_test SOURCES scene_test.cpp DEPS ctr_scene_test_acceptance LABELS sanitize)
