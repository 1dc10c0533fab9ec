ctr_add_test(roadmap_test
  SOURCES sampler_test.cpp planner_test.cpp file_test.cpp build_test.cpp goal_test.cpp
  DEPS ctr_roadmap
  LABELS "sanitize;threads")
if(TARGET ctr_scene AND TARGET ctr_kinematics AND TARGET ctr_anatomy)
  ctr_add_test(roadmap_scene_test SOURCES scene_test.cpp DEPS ctr_roadmap LABELS "sanitize" COST 26
               ONE_PROCESS_SANITIZED)
  if(TARGET ctr_anatomy_test_meshes)
    ctr_add_test(roadmap_feasibility_diagnosis_test SOURCES feasibility_diagnosis_test.cpp
                 DEPS ctr_roadmap ctr_anatomy_test_meshes LABELS "sanitize;threads")
  endif()
endif()
# The MPI build test needs mpirun and ctrguide-mpi.
find_program(CTR_MPIRUN mpirun)
if(TARGET ctrguide-mpi AND CTR_MPIRUN)
  add_test(NAME roadmap_mpi_2ranks
           COMMAND ${CMAKE_COMMAND} -DMPIRUN=${CTR_MPIRUN} -DEXE=$<TARGET_FILE:ctrguide-mpi>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/mpi_test
                   -DAPP=$<$<TARGET_EXISTS:ctrguide>:$<TARGET_FILE:ctrguide>>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.cmake)
  set_tests_properties(roadmap_mpi_2ranks PROPERTIES LABELS "mpi" TIMEOUT 120)
endif()
ctr_add_test(roadmap_failure_test SOURCES failure_test.cpp DEPS ctr_roadmap LABELS "sanitize")
