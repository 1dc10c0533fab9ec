# ctr_kinematics: tube mechanics. Links Eigen and the header-only ctr_core (units in the public
# headers, the content hash) only (STYLE: the link lines are the architecture).
ctr_add_module(kinematics
  SOURCES robot_model.cpp tip_to_base.cpp base_to_tip.cpp stability.cpp jacobian.cpp
          configuration.cpp
  PUBLIC_DEPS Eigen3::Eigen ctr_core)
