# The task end to end: a committed fixture roadmap (tests/data/default-core.rmap), the planner,
# the IK and the robot. Release suite only (tens of seconds of simulated following).
ctr_add_test(task_e2e_test
  SOURCES task_e2e_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap ctr_scene ctr_ik ctr_haptics)
ctr_add_test(session_robot_test
  SOURCES robot_test.cpp
  DEPS ctr_session ctr_ik
  LABELS "sanitize")
ctr_add_test(session_log_test
  SOURCES session_log_test.cpp
  DEPS ctr_session ctr_haptics
  LABELS "sanitize")
ctr_add_test(session_e2e_test
  SOURCES session_e2e_test.cpp
  DEPS ctr_session ctr_planner ctr_roadmap ctr_scene ctr_ik ctr_haptics)
