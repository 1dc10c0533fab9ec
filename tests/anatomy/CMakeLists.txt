# Anatomy tests. FCL is the exact distance reference (only in collision_test.cpp).
find_package(fcl REQUIRED)
add_library(ctr_anatomy_test_meshes STATIC test_meshes.cpp)
target_link_libraries(ctr_anatomy_test_meshes PUBLIC ctr_anatomy)
ctr_target_defaults(ctr_anatomy_test_meshes)

ctr_add_test(anatomy_generator_test SOURCES generator_test.cpp DEPS ctr_anatomy LABELS sanitize)
ctr_add_test(anatomy_mesh_test SOURCES mesh_test.cpp DEPS ctr_anatomy_test_meshes LABELS sanitize)
ctr_add_test(anatomy_tree_test SOURCES tree_test.cpp DEPS ctr_anatomy_test_meshes LABELS "sanitize;threads")
ctr_add_test(anatomy_inside_test SOURCES inside_test.cpp DEPS ctr_anatomy_test_meshes LABELS sanitize)
ctr_add_test(anatomy_collision_test SOURCES collision_test.cpp DEPS ctr_anatomy_test_meshes fcl
             LABELS sanitize)
ctr_add_test(anatomy_failure_test SOURCES failure_test.cpp DEPS ctr_anatomy_test_meshes LABELS "sanitize")
