# ctr_scene: scene files (YAML) to Scene: robot (ctr_config), anatomy (ctr_anatomy), base pose,
# targets, thresholds. config/scenes/default.yaml is embedded at build time (defaultScene()).
set(CTR_DEFAULT_SCENE_YAML ${PROJECT_SOURCE_DIR}/config/scenes/default.yaml)
file(READ ${CTR_DEFAULT_SCENE_YAML} CTR_DEFAULT_SCENE_TEXT)
configure_file(default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CTR_DEFAULT_SCENE_YAML})

find_package(yaml-cpp REQUIRED)
ctr_add_module(scene
  SOURCES scene.cpp acceptance.cpp ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp
  PUBLIC_DEPS ctr_anatomy ctr_config ctr_kinematics
  PRIVATE_DEPS ctr_core yaml-cpp)
