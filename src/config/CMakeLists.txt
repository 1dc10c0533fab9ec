# ctr_config: robot files (YAML) to kinematics models. yaml-cpp stays private (STYLE).
# The default robot file is embedded at build time, so an installed ctrguide needs no source tree.
set(CTR_DEFAULT_ROBOT_YAML_REL config/robots/paper-table2.yaml)
set(CTR_DEFAULT_ROBOT_YAML ${PROJECT_SOURCE_DIR}/${CTR_DEFAULT_ROBOT_YAML_REL})
file(READ ${CTR_DEFAULT_ROBOT_YAML} CTR_DEFAULT_ROBOT_TEXT)
string(FIND "${CTR_DEFAULT_ROBOT_TEXT}" ")ctr_robot_yaml\"" CTR_DELIMITER_AT)
if(NOT CTR_DELIMITER_AT EQUAL -1)
  message(FATAL_ERROR "${CTR_DEFAULT_ROBOT_YAML} contains the raw-string delimiter used to embed it")
endif()
configure_file(default_robot.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CTR_DEFAULT_ROBOT_YAML})

find_package(yaml-cpp REQUIRED)
ctr_add_module(config
  SOURCES robot_file.cpp ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp
  PUBLIC_DEPS ctr_kinematics
  PRIVATE_DEPS yaml-cpp)
target_compile_definitions(ctr_config PRIVATE CTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_property(SOURCE robot_file.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             CTR_DATA_FROM_BINDIR="${CTR_DATA_FROM_BINDIR}")
