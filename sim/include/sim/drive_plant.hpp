// The arm behind the drive bus: the simulated arm (sim::RobotSim, true dynamics; the iiwa by default) with no robot
// controller in between, so no gravity compensation (SimConfig::gravity_compensation = false: the
// drives apply the whole torque the bus carries), one simulated motor per joint (firmware::SimMotor, the
// firmware's motor HAL) and each joint's holding brake. An engaged brake holds its joint where it
// engaged, up to its holding torque (the joint's effort limit): modelled as the torque that keeps the
// joint there, g_j(q) + K (q_lock - q) - B v, clamped. Used by iiwa-drive-sim and the in-process bus
// tests. No allocation after construction. A template on the joint count N (instantiated for
// SOLVER_JOINT_COUNTS); sim::DrivePlant is the 7-joint one.
#pragma once

#include <array>
#include <firmware/sim_motor.hpp>
#include <sim/robot_sim.hpp>

namespace sim {

namespace generic {

// The arm of N joints behind its N drives (one drive per joint: the bus's node count, firmware/, can/).
template <int N>
class DrivePlant {
 public:
  static constexpr int kJoints = N;
  using VectorQ = solver::generic::VectorQ<N>;

  // control_dt of `c` is the plant's step; gravity_compensation is forced off. Throws on a bad config.
  DrivePlant(SimConfig<N> c, const VectorQ& q0);

  std::array<firmware::SimMotor, N>& motors() noexcept { return motors_; }
  // One step: the motors' torques (or the brakes') for control_dt, then the encoders' new positions.
  SimStatus step() noexcept;

  const RobotSim<N>& arm() const noexcept { return arm_; }
  RobotSim<N>& arm() noexcept { return arm_; }
  const VectorQ& applied() const noexcept { return applied_; }  // the last step's joint torques

 private:
  void publish() noexcept;

  RobotSim<N> arm_;
  std::array<firmware::SimMotor, N> motors_{};
  std::array<bool, N> was_braked_{};
  VectorQ q_lock_ = VectorQ::Zero();
  VectorQ applied_ = VectorQ::Zero();
};

}  // namespace generic

using DrivePlant = generic::DrivePlant<7>;

}  // namespace sim
