// The arm behind the drive bus: the simulated iiwa (sim::RobotSim, true dynamics) with no robot
// controller in between, so no gravity compensation (SimConfig::gravity_compensation = false: the
// drives apply the whole torque the bus carries), one simulated motor per joint (firmware::SimMotor, the
// firmware's motor HAL) and each joint's holding brake. An engaged brake holds its joint where it
// engaged, up to its holding torque (the joint's effort limit): modelled as the torque that keeps the
// joint there, g_j(q) + K (q_lock - q) - B v, clamped. Used by iiwa-drive-sim and the in-process bus
// tests. No allocation after construction.
#pragma once

#include <array>
#include <firmware/sim_motor.hpp>
#include <sim/robot_sim.hpp>

namespace sim {

class DrivePlant {
 public:
  static constexpr int kJoints = 7;  // the drive bus's node count (firmware/, can/): the iiwa's seven
  static_assert(kJoints == solver::kNq, "one drive per joint of the arm");

  // control_dt of `c` is the plant's step; gravity_compensation is forced off. Throws on a bad config.
  DrivePlant(sim::SimConfig c, const sim::VectorQ& q0);

  std::array<firmware::SimMotor, kJoints>& motors() noexcept { return motors_; }
  // One step: the motors' torques (or the brakes') for control_dt, then the encoders' new positions.
  sim::SimStatus step() noexcept;

  const sim::RobotSim& arm() const noexcept { return arm_; }
  sim::RobotSim& arm() noexcept { return arm_; }
  const sim::VectorQ& applied() const noexcept { return applied_; }  // the last step's joint torques

 private:
  void publish() noexcept;

  sim::RobotSim arm_;
  std::array<firmware::SimMotor, kJoints> motors_{};
  std::array<bool, kJoints> was_braked_{};
  sim::VectorQ q_lock_ = sim::VectorQ::Zero();
  sim::VectorQ applied_ = sim::VectorQ::Zero();
};

}  // namespace sim
