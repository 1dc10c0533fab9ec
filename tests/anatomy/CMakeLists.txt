# Anatomy tests. FCL is the exact distance reference (only in collision_test.cpp).
find_package(fcl REQUIRED)
add_library(ctr_anatomy_test_meshes STATIC test_meshes.cpp)
target_link_libraries(ctr_anatomy_test_meshes PUBLIC ctr_anatomy)
ctr_target_defaults(ctr_anatomy_test_meshes)

ctr_add_test(anatomy_generator_test SOURCES generator_test.cpp DEPS ctr_anatomy LABELS sanitize
             COST 17)
ctr_add_test(anatomy_mesh_test SOURCES mesh_test.cpp DEPS ctr_anatomy_test_meshes LABELS sanitize)
ctr_add_test(anatomy_tree_test SOURCES tree_test.cpp DEPS ctr_anatomy_test_meshes LABELS "sanitize;threads")
ctr_add_test(anatomy_inside_test SOURCES inside_test.cpp DEPS ctr_anatomy_test_meshes LABELS sanitize
             COST 27)
ctr_add_test(anatomy_collision_test SOURCES collision_test.cpp DEPS ctr_anatomy_test_meshes fcl
             LABELS sanitize)
ctr_add_test(anatomy_failure_test SOURCES failure_test.cpp DEPS ctr_anatomy_test_meshes LABELS "sanitize")
# MAT files (loadMatMesh): written at test time with matio's writer, linked to these tests only.
ctr_add_test(anatomy_mat_test SOURCES mat_test.cpp DEPS ctr_anatomy_test_meshes PkgConfig::CTR_MATIO
             LABELS sanitize)
if(TARGET ctr_scene)
  ctr_add_test(anatomy_mat_scene_test SOURCES mat_scene_test.cpp
               DEPS ctr_scene ctr_anatomy_test_meshes PkgConfig::CTR_MATIO LABELS sanitize)
endif()
ctr_add_test(anatomy_tip_route_test SOURCES tip_route_test.cpp DEPS ctr_anatomy_test_meshes
             LABELS sanitize)
