# Runs a tiny 2-rank build with ctrguide-mpi, then checks the file with a second run (which
# must find it complete). Variables: MPIRUN, EXE, OUT.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(ENV{OMPI_ALLOW_RUN_AS_ROOT} 1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT_CONFIRM} 1)
set(ENV{OMPI_MCA_plm} isolated)
set(ENV{OMPI_MCA_btl} self,vader)
set(ENV{OMPI_MCA_rmaps_base_oversubscribe} 1)
set(args --scene synthetic --out ${OUT}/m.rmap --vertices 3000 --gamma 0.3,0.9 --seed 7
    --block-size 256 --threads 1 --distributed-edges-min 0 --quiet)
execute_process(COMMAND ${MPIRUN} --oversubscribe -np 2 ${EXE} ${args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 100)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ctrguide-mpi failed (${rc})")
endif()
if(NOT EXISTS ${OUT}/m.rmap)
  message(FATAL_ERROR "no roadmap written")
endif()
if(NOT out MATCHES "vertices 3000")
  message(FATAL_ERROR "unexpected output")
endif()
execute_process(COMMAND ${MPIRUN} --oversubscribe -np 2 ${EXE} ${args}
                RESULT_VARIABLE rc2 OUTPUT_VARIABLE out2 ERROR_VARIABLE err2 TIMEOUT 60)
if(NOT rc2 EQUAL 0 OR NOT out2 MATCHES "already holds")
  message(FATAL_ERROR "second run did not recognise the file: ${out2}${err2}")
endif()
# Same seed on 3 ranks and on threads (ctrguide, when built): the same vertices, in order.
execute_process(COMMAND ${MPIRUN} --oversubscribe -np 3 ${EXE} --scene synthetic
                --out ${OUT}/m3.rmap --vertices 3000 --gamma 0.3,0.9 --seed 7 --block-size 256
                --threads 1 --quiet RESULT_VARIABLE rc3 OUTPUT_VARIABLE out3 ERROR_VARIABLE err3
                TIMEOUT 100)
if(NOT rc3 EQUAL 0)
  message(FATAL_ERROR "3-rank build failed: ${out3}${err3}")
endif()
if(APP)
  execute_process(COMMAND ${APP} roadmap build --scene synthetic --out ${OUT}/t.rmap
                  --vertices 3000 --gamma 0.3,0.9 --seed 7 --block-size 256 --threads 2 --quiet
                  RESULT_VARIABLE rct OUTPUT_VARIABLE outt ERROR_VARIABLE errt TIMEOUT 60)
  if(NOT rct EQUAL 0)
    message(FATAL_ERROR "threaded build failed: ${outt}${errt}")
  endif()
  set(digests)
  set(graphs)
  foreach(f m m3 t)
    execute_process(COMMAND ${APP} roadmap info --json ${OUT}/${f}.rmap OUTPUT_VARIABLE js
                    RESULT_VARIABLE rci)
    if(NOT rci EQUAL 0)
      message(FATAL_ERROR "info ${f}.rmap failed")
    endif()
    string(REGEX MATCH "\"vertex_digest\": \"([0-9a-f]+)\"" _ "${js}")
    list(APPEND digests "${CMAKE_MATCH_1}")
    # m.rmap's edges were planned across the 2 ranks (--distributed-edges-min 0), the others'
    # on one process: the same exact planner must give the same graph.
    string(REGEX MATCH "\"edges\": ([0-9]+),[^\n]*\n[^\n]*\"directed_selections\": ([0-9]+)" _ "${js}")
    list(APPEND graphs "${CMAKE_MATCH_1}/${CMAKE_MATCH_2}")
  endforeach()
  list(REMOVE_DUPLICATES graphs)
  list(LENGTH graphs ng)
  if(NOT ng EQUAL 1 OR graphs STREQUAL "/")
    message(FATAL_ERROR "graphs differ between ranks and threads (edges/selections): ${graphs}")
  endif()
  message("edges/directed selections on 2 ranks, 3 ranks and 2 threads: ${graphs}")
  list(REMOVE_DUPLICATES digests)
  list(LENGTH digests nd)
  if(NOT nd EQUAL 1)
    message(FATAL_ERROR "vertex sets differ between 2 ranks, 3 ranks and threads: ${digests}")
  endif()
  message("2 ranks, 3 ranks and 2 threads: vertex digest ${digests}")
endif()
