# ctr_haptics: device driver, simulated device, 1 kHz loop, frictional constraints, session logs.
# Links Eigen and (for the forbidden region) the anatomy; never IK, planner or renderer.
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
# The default haptics file is embedded at build time (an installed ctrguide needs no source tree).
set(CTR_DEFAULT_HAPTICS_YAML ${PROJECT_SOURCE_DIR}/config/haptics/default.yaml)
file(READ ${CTR_DEFAULT_HAPTICS_YAML} CTR_DEFAULT_HAPTICS_TEXT)
string(FIND "${CTR_DEFAULT_HAPTICS_TEXT}" ")ctr_haptics_yaml\"" CTR_HAPTICS_DELIMITER_AT)
if(NOT CTR_HAPTICS_DELIMITER_AT EQUAL -1)
  message(FATAL_ERROR "${CTR_DEFAULT_HAPTICS_YAML} contains the raw-string delimiter used to embed it")
endif()
configure_file(default_haptics.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_haptics.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CTR_DEFAULT_HAPTICS_YAML})
set(CTR_HAPTICS_SOURCES
  ${CMAKE_CURRENT_BINARY_DIR}/default_haptics.cpp crc32c.cpp cobs.cpp protocol.cpp friction.cpp constraints.cpp tick.cpp
  serial_device.cpp sim_device.cpp sim_pty.cpp sim_protocol.cpp sim_tick.cpp fault_spec.cpp keyboard_device.cpp log_record.cpp log_v1.cpp log_file.cpp loop.cpp config.cpp)
set(CTR_HAPTICS_PUBLIC_DEPS ctr_core Eigen3::Eigen Threads::Threads)
if(TARGET ctr_anatomy AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/anatomy_surface.cpp)
  list(APPEND CTR_HAPTICS_SOURCES anatomy_surface.cpp)
  list(APPEND CTR_HAPTICS_PUBLIC_DEPS ctr_anatomy)
else()
  list(APPEND CTR_HAPTICS_SOURCES anatomy_surface_none.cpp)
endif()
ctr_add_module(haptics
  SOURCES ${CTR_HAPTICS_SOURCES}
  PUBLIC_DEPS ${CTR_HAPTICS_PUBLIC_DEPS}
  PRIVATE_DEPS Boost::headers yaml-cpp util)
if(CTR_SANITIZER STREQUAL "thread")
  # Boost.Asio's headers use std::atomic_thread_fence, which GCC flags under TSan (-Wtsan).
  set_source_files_properties(serial_device.cpp PROPERTIES COMPILE_OPTIONS -Wno-tsan)
endif()
# The app links every module that exists; tell cmd_haptics.cpp whether the anatomy and scene
# modules are there (they are configured before haptics).
if(TARGET ctr_anatomy AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/anatomy_surface.cpp)
  target_compile_definitions(ctr_haptics INTERFACE CTR_HAPTICS_HAS_ANATOMY=1)
endif()
if(TARGET ctr_scene)
  target_compile_definitions(ctr_haptics INTERFACE CTR_HAPTICS_HAS_SCENE=1)
endif()
