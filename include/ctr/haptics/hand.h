#pragma once
// The simulated user's hand on a haptic device: what the simulated device (sim_device.h) and
// the in-process deterministic session (session/engine.h) integrate, one model for both.
//   m a = k_grip (x_intent - x) + c_grip (v_intent - v) - c v + F_device   (semi-implicit Euler)

#include <string>

#include <Eigen/Core>

namespace ctr::haptics {

/// The simulated user's hand (device frame D, SI).
struct HandModel {
  double mass = 0.15;             ///< hand + handle [kg]
  double damping = 2.0;           ///< device and arm damping [N s/m]
  double grip_stiffness = 40.0;   ///< spring pulling the hand to the intent [N/m]
  double grip_damping = 4.0;      ///< [N s/m]
  std::string intent = "circle";  ///< circle | line | hold | random
  double amplitude = 0.02;        ///< [m]
  double frequency_hz = 0.25;
};

/// The hand's state (device frame D, SI).
struct HandState {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< position [m]
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  ///< velocity [m/s]
};

/// One step of dt seconds: the grip pulls towards the intent (x_i, v_i), the device pushes with
/// f_applied [N]. Allocation free.
inline void stepHand(const HandModel& h, HandState& s, const Eigen::Vector3d& x_i,
                     const Eigen::Vector3d& v_i, const Eigen::Vector3d& f_applied, double dt) {
  const Eigen::Vector3d f_total =
      h.grip_stiffness * (x_i - s.x) + h.grip_damping * (v_i - s.v) - h.damping * s.v + f_applied;
  s.v += dt * f_total / h.mass;
  s.x += dt * s.v;
}

}  // namespace ctr::haptics
