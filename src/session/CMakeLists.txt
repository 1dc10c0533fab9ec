# ctr_session: what runs the parts together (APP.md 2). So far the robot of record (rate-limited
# actuators following q_opt, never into an unsafe configuration), headless path following, and
# the planned path as the IK pool's guidance and the haptic loop's snapshot.
ctr_add_module(session
  SOURCES robot.cpp follow.cpp guidance.cpp
  PUBLIC_DEPS ctr_planner ctr_haptics ctr_ik ctr_kinematics Eigen3::Eigen)
