# ctr_roadmap: vertex sampling (threads), local planner, the roadmap file. Links Eigen, Threads
# and libxxhash; with the kinematics, anatomy and scene modules present it also provides the
# real sampler (scene_evaluator.cpp). MPI lives only in the separate ctrguide-mpi executable.
find_path(CTR_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(CTR_XXHASH_LIBRARY xxhash REQUIRED)
find_path(CTR_NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

set(CTR_ROADMAP_SOURCES types.cpp sampler.cpp block_ledger.cpp journal.cpp builder.cpp
    progress_text.cpp local_planner.cpp tip_index.cpp candidate_index.cpp csr_graph.cpp
    roadmap_file.cpp
    build.cpp goal.cpp goal_explore.cpp synthetic.cpp info.cpp command.cpp prune.cpp)
set(CTR_ROADMAP_SCENE_DEPS)
if(TARGET ctr_kinematics AND TARGET ctr_anatomy)
  list(APPEND CTR_ROADMAP_SOURCES scene_evaluator.cpp)
  set(CTR_ROADMAP_SCENE_DEPS ctr_kinematics ctr_anatomy)
  if(TARGET ctr_scene)
    list(APPEND CTR_ROADMAP_SCENE_DEPS ctr_scene)
    list(APPEND CTR_ROADMAP_SOURCES feasibility.cpp)
  endif()
endif()

ctr_add_module(roadmap
  SOURCES ${CTR_ROADMAP_SOURCES}
  PUBLIC_DEPS ctr_core Eigen3::Eigen Threads::Threads ${CTR_ROADMAP_SCENE_DEPS}
  PRIVATE_DEPS ${CTR_XXHASH_LIBRARY})
target_include_directories(ctr_roadmap PRIVATE ${CTR_XXHASH_INCLUDE_DIR}
                                               ${CTR_NANOFLANN_INCLUDE_DIR})
if(CTR_ROADMAP_SCENE_DEPS)
  target_compile_definitions(ctr_roadmap PUBLIC CTR_ROADMAP_WITH_KINEMATICS=1)
endif()
if(TARGET ctr_scene)
  target_compile_definitions(ctr_roadmap PUBLIC CTR_ROADMAP_WITH_SCENE=1)
endif()

# ctrguide-mpi: the distributed builder (coordinator rank 0, workers 1..N-1).
if(CTR_WITH_MPI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mpi_main.cpp)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    add_executable(ctrguide-mpi mpi_main.cpp)
    target_link_libraries(ctrguide-mpi PRIVATE ctr_roadmap MPI::MPI_CXX)
    if(TARGET ctr_config)
      target_link_libraries(ctrguide-mpi PRIVATE ctr_config)
    endif()
    target_include_directories(ctrguide-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    ctr_target_defaults(ctrguide-mpi)
  else()
    message(STATUS "MPI not found: ctrguide-mpi is not built")
  endif()
endif()
