# The ctrguide executable: one binary, sub-commands registered by src/app/cmd_*.cpp.
# MPI stays out of it (ctrguide-mpi is built by src/roadmap), so start-up stays fast.
file(GLOB CTR_APP_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(ctrguide main.cpp command_registry.cpp ${CTR_APP_COMMANDS})
target_include_directories(ctrguide PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_precompile_headers(ctrguide PRIVATE <CLI/CLI.hpp>)
foreach(m kinematics config anatomy scene roadmap ik haptics)
  if(TARGET ctr_${m})
    target_link_libraries(ctrguide PRIVATE ctr_${m})
  endif()
endforeach()
ctr_target_defaults(ctrguide)
