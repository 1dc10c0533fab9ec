# ctr_session: what runs the parts together (APP.md 2): the robot of record, the deterministic
# IK schedule, the session engine (haptic tick, IK, robot, supervisor, targets, planner on
# request), simulated operators, session logs v2, metrics, deterministic runs and headless replay.
ctr_add_module(session
  SOURCES robot.cpp det_ik.cpp follow.cpp guidance.cpp session_log.cpp engine.cpp operator.cpp
          metrics.cpp plan_improver.cpp run_summary.cpp session.cpp realtime.cpp
          realtime_device.cpp latency_probe.cpp live_publisher.cpp
  PUBLIC_DEPS ctr_planner ctr_haptics ctr_ik ctr_scene ctr_roadmap ctr_kinematics Eigen3::Eigen)
# Program version and build id for session-log headers (the commit at configure time).
find_package(Git QUIET)
set(CTR_BUILD_ID "unknown")
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE CTR_BUILD_ID OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT CTR_BUILD_ID)
    set(CTR_BUILD_ID "unknown")
  endif()
endif()
set_source_files_properties(session.cpp PROPERTIES COMPILE_DEFINITIONS
  "CTR_VERSION=\"${PROJECT_VERSION}\";CTR_BUILD_ID=\"${CTR_BUILD_ID}\"")
