# Google Benchmark programs: bench/<module>_bench.cpp -> bench_<module>, linked to ctr_<module>
# (plus whatever the module links). Run them with --benchmark_repetitions for medians and tails.
file(GLOB CTR_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src IN LISTS CTR_BENCH_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  string(REPLACE "_bench" "" module ${stem})
  if(TARGET ctr_${module})
    add_executable(bench_${module} ${src})
    target_link_libraries(bench_${module} PRIVATE ctr_${module} benchmark::benchmark)
    foreach(extra kinematics config anatomy scene)
      if(TARGET ctr_${extra})
        target_link_libraries(bench_${module} PRIVATE ctr_${extra})
      endif()
    endforeach()
    ctr_use_test_source_dir(bench_${module})  # CTR_SOURCE_DIR: no checkout path in the objects
    ctr_target_defaults(bench_${module})
  endif()
endforeach()
