# End-to-end tests of the ctrguide executable: shell scripts run the built binary and check its
# output and exit codes (bash + awk only, so they run on a bare Debian).
if(TARGET ctrguide)
  add_test(NAME app_fk_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fk_cli_test.sh $<TARGET_FILE:ctrguide>
                   ${PROJECT_SOURCE_DIR})
  add_test(NAME app_demo_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_cli_test.sh $<TARGET_FILE:ctrguide>
                   ${CMAKE_CURRENT_BINARY_DIR}/demo_out ${PROJECT_SOURCE_DIR}/tests/data/default-core.rmap
                   kinematics)
  # The whole job on the fixture roadmap, a 30 s session (release only: ~25 s; minutes under
  # ASan).
  add_test(NAME app_demo_session
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_cli_test.sh $<TARGET_FILE:ctrguide>
                   ${CMAKE_CURRENT_BINARY_DIR}/demo_session_out
                   ${PROJECT_SOURCE_DIR}/tests/data/default-core.rmap session)
  set_tests_properties(app_demo_session PROPERTIES TIMEOUT 300 COST 32)
  # The roadmap cache: a small roadmap built on first use, reused, rebuilt when damaged
  # (release only: sampling under ASan takes minutes).
  add_test(NAME app_demo_cache
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/demo_cli_test.sh $<TARGET_FILE:ctrguide>
                   ${CMAKE_CURRENT_BINARY_DIR}/demo_cache_out
                   ${PROJECT_SOURCE_DIR}/tests/data/default-core.rmap cache)
  set_tests_properties(app_demo_cache PROPERTIES TIMEOUT 300 COST 19)
  # `scene check --legs` on the fixture roadmap (release only: 26 leg sessions).
  add_test(NAME app_scene_legs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scene_legs_test.sh $<TARGET_FILE:ctrguide>
                   ${PROJECT_SOURCE_DIR}/tests/data/default-core.rmap)
  set_tests_properties(app_scene_legs PROPERTIES TIMEOUT 300 COST 25)
  add_test(NAME app_plan_default
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plan_default_test.sh $<TARGET_FILE:ctrguide>
                   ${PROJECT_SOURCE_DIR}/tests/data/default-core.rmap)
  set_tests_properties(app_plan_default PROPERTIES TIMEOUT 120)
  add_test(NAME app_cli_table
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_table_test.sh $<TARGET_FILE:ctrguide>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(app_fk_cli PROPERTIES LABELS "sanitize" TIMEOUT 120 COST 25)
  set_tests_properties(app_demo_cli PROPERTIES LABELS "sanitize" TIMEOUT 120)
  # The table runs ~100 commands; one (ik --target-index 99999) must generate the default scene
  # to know its targets (24 s under ASan, 3 s in release); each command's start-up (about 260
  # shared libraries, most of them pulled in by OpenCV) takes 0.5 s in release: 52 s in release,
  # minutes under ASan.
  set_tests_properties(app_cli_table PROPERTIES LABELS "sanitize" TIMEOUT 900 COST 125)
  # The asan preset builds only target tests_sanitize (ctr_label_test_targets): make it build
  # the executable these tests run.
  set_property(GLOBAL APPEND PROPERTY CTR_TESTS_sanitize ctrguide)
endif()

# `cmake --install` into a temporary prefix, then the installed ctrguide run from a directory
# outside the source tree under strace: fails if any run touches the source tree (docs/install.md).
# The installed binaries must exist: run it after a full build (ctest does not build).
if(TARGET ctrguide)
  if(TARGET ctrguide-mpi)
    set(ctr_expect_mpi 1)
  else()
    set(ctr_expect_mpi 0)
  endif()
  add_test(NAME app_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_COMMAND}
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:ctrguide>
                   ${ctr_expect_mpi})
  # 77: strace missing or not allowed to trace here (the source-tree check could not be made).
  set_tests_properties(app_install PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 COST 27)
endif()
