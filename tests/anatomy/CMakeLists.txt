# Anatomy tests. FCL is the exact distance reference (only in collision_test.cpp).
find_package(fcl REQUIRED)
add_library(ctr_anatomy_test_meshes STATIC test_meshes.cpp)
target_link_libraries(ctr_anatomy_test_meshes PUBLIC ctr_anatomy)
ctr_target_defaults(ctr_anatomy_test_meshes)

ctr_add_test(anatomy_generator_test SOURCES generator_test.cpp DEPS ctr_anatomy LABELS sanitize)
