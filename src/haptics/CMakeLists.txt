# ctr_haptics: device driver, simulated device, 1 kHz loop, frictional constraints, session logs.
# Links Eigen and (for the forbidden region) the anatomy; never IK, planner or renderer.
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
set(CTR_HAPTICS_SOURCES
  crc32c.cpp cobs.cpp protocol.cpp friction.cpp constraints.cpp tick.cpp
  serial_device.cpp sim_device.cpp keyboard_device.cpp session_log.cpp loop.cpp config.cpp)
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
target_compile_definitions(ctr_haptics PRIVATE CTR_HAPTICS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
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
