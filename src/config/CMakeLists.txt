# ctr_config: robot files (YAML) to kinematics models. yaml-cpp stays private (STYLE).
# The shipped robot files are embedded at build time, so an installed ctrguide needs no source
# tree: the default (paper-table2.yaml, the authors' convention) and the same robot with
# physical transmissions (paper-table2-transmission.yaml).
set(CTR_EMBEDDED_ROBOTS paper-table2 paper-table2-transmission)
set(CTR_EMBEDDED_ROBOT_ENTRIES "")
foreach(robot IN LISTS CTR_EMBEDDED_ROBOTS)
  set(yaml ${PROJECT_SOURCE_DIR}/config/robots/${robot}.yaml)
  file(READ ${yaml} text)
  string(FIND "${text}" ")ctr_robot_yaml\"" delimiter_at)
  if(NOT delimiter_at EQUAL -1)
    message(FATAL_ERROR "${yaml} contains the raw-string delimiter used to embed it")
  endif()
  string(APPEND CTR_EMBEDDED_ROBOT_ENTRIES
         "    {\"${robot}\", R\"ctr_robot_yaml(${text})ctr_robot_yaml\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${yaml})
endforeach()
configure_file(default_robot.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp @ONLY)

find_package(yaml-cpp REQUIRED)
ctr_add_module(config
  SOURCES robot_file.cpp ${CMAKE_CURRENT_BINARY_DIR}/default_robot.cpp
  PUBLIC_DEPS ctr_kinematics
  PRIVATE_DEPS yaml-cpp)
target_include_directories(ctr_config PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
