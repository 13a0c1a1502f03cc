#include "sim/drive_plant.hpp"

#include <algorithm>

namespace sim {

namespace generic {

namespace {
// The bare arm behind the drives: no KUKA controller, so neither its gravity compensation nor its
// safety controller (sim/safety_monitor.hpp); the drives' firmware clamps and stops on its own.
template <int N>
SimConfig<N> bare_arm(SimConfig<N> c) {
  c.gravity_compensation = false;
  c.safety.mode = sim::SafetyMode::Off;
  return c;
}
}  // namespace

template <int N>
DrivePlant<N>::DrivePlant(SimConfig<N> c, const VectorQ& q0) : arm_(bare_arm(c)) {
  arm_.reset(q0, VectorQ::Zero());
  q_lock_ = q0;
  was_braked_.fill(true);
  publish();
}

template <int N>
void DrivePlant<N>::publish() noexcept {
  const Measurement<N>& m = arm_.measurement();
  for (int j = 0; j < kJoints; ++j) motors_[static_cast<std::size_t>(j)].set_position(m.q(j));
}

template <int N>
SimStatus DrivePlant<N>::step() noexcept {
  const robots::Arm<N>& robot = arm_.robot().template arm<N>();
  VectorQ g;
  robot.model->gravity(arm_.q(), g);
  // The brake's stiffness and damping at a 1 ms step (the robot's, robots::SimSettings), scaled down for
  // longer steps.
  const robots::SimSettings& brake = arm_.robot().sim;
  for (int j = 0; j < kJoints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const firmware::SimMotor& m = motors_[i];
    if (m.brake()) {
      if (!was_braked_[i]) q_lock_(j) = arm_.q()(j);  // the brake closes here
      const double r = 1e-3 / arm_.config().control_dt;
      const double hold =
          g(j) + brake.brake_stiffness * r * r * (q_lock_(j) - arm_.q()(j)) - brake.brake_damping * r * arm_.v()(j);
      const double limit = robot.limits.effort[i];
      applied_(j) = std::clamp(hold, -limit, limit);
    } else {
      applied_(j) = m.torque();
    }
    was_braked_[i] = m.brake();
  }
  const SimStatus s = arm_.step(applied_);
  publish();
  return s;
}

#define SIM_DRIVE_PLANT(n) template class DrivePlant<n>;
SOLVER_JOINT_COUNTS(SIM_DRIVE_PLANT)
#undef SIM_DRIVE_PLANT

}  // namespace generic

}  // namespace sim
