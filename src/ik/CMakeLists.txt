# ctr_ik: on-line inverse kinematics (SPEC 6). NLopt stays private (STYLE: heavy headers in .cpp).
# The scene adapter (scene_collision.cpp) is built when ctr_scene exists; CTR_IK_HAS_SCENE tells
# users (the app, the bench) whether it is there.
find_package(NLopt REQUIRED)
set(CTR_IK_SOURCES cost.cpp optimizer.cpp jdamp.cpp pool.cpp cold_start.cpp)
set(CTR_IK_PUBLIC_DEPS ctr_core ctr_kinematics Threads::Threads)
if(TARGET ctr_scene AND TARGET ctr_anatomy)
  list(APPEND CTR_IK_SOURCES scene_collision.cpp)
  list(APPEND CTR_IK_PUBLIC_DEPS ctr_scene ctr_anatomy)
endif()
ctr_add_module(ik
  SOURCES ${CTR_IK_SOURCES}
  PUBLIC_DEPS ${CTR_IK_PUBLIC_DEPS}
  PRIVATE_DEPS NLopt::nlopt)
# CTR_HAS_IK lets src/app/cmd_ik.cpp compile to nothing in a build without this module.
target_compile_definitions(ctr_ik PUBLIC CTR_HAS_IK=1)
if(TARGET ctr_scene AND TARGET ctr_anatomy)
  target_compile_definitions(ctr_ik PUBLIC CTR_IK_HAS_SCENE=1)
endif()
