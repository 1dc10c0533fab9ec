# The task end to end: a committed fixture roadmap (tests/data/default-core.rmap), the planner,
# the IK and the robot. Release suite only (tens of seconds of simulated following).
ctr_add_test(task_e2e_test
  SOURCES task_e2e_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap ctr_scene ctr_ik ctr_haptics
  COST 45)
# The authors' task (../shared; skips without it): a 200k roadmap built at test time, cached
# in the build tree. Release suite only.
ctr_add_test(authors_task_test
  SOURCES authors_task_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap ctr_scene ctr_ik
  COST 60)
ctr_add_test(session_robot_test
  SOURCES robot_test.cpp
  DEPS ctr_session ctr_ik
  LABELS "sanitize")
ctr_add_test(session_log_test
  SOURCES session_log_test.cpp
  DEPS ctr_session ctr_haptics
  LABELS "sanitize")
ctr_add_test(session_plan_improver_test
  SOURCES plan_improver_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap ctr_scene ctr_ik ctr_haptics)
ctr_add_test(session_plan_improver_threads_test
  SOURCES plan_improver_threads_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap
  LABELS "sanitize;threads")
ctr_add_test(session_e2e_test
  SOURCES session_e2e_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap ctr_scene ctr_ik ctr_haptics)
# The real-time session (session/realtime.h): its parts through the library (the loop's tick
# sink, the simulated device's external intent, a short session with the stop token and a
# scripted step), and end to end through the ctrguide binary (a guided session over a pty with
# a stall and a disconnect; replay of a real-time log). Release suite: each runs tens of
# seconds of real time; nothing in them asserts a timing.
ctr_add_test(session_realtime_parts_test
  SOURCES realtime_parts_test.cpp
  DEPS ctr_session ctr_haptics ctr_ik)
if(TARGET ctrguide)
  ctr_add_test(session_realtime_e2e_test
    SOURCES realtime_e2e_test.cpp
    DEPS ctr_session ctr_haptics
    COST 36)
  target_compile_definitions(session_realtime_e2e_test PRIVATE
                             CTR_CTRGUIDE="$<TARGET_FILE:ctrguide>")
  add_dependencies(session_realtime_e2e_test ctrguide)
endif()
