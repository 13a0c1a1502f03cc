#include "sim/drive_plant.hpp"

#include <algorithm>

namespace sim {

namespace {
// The bare arm behind the drives: no KUKA controller, so neither its gravity compensation nor its
// safety controller (sim/safety_monitor.hpp); the drives' firmware clamps and stops on its own.
sim::SimConfig bare_arm(sim::SimConfig c) {
  c.gravity_compensation = false;
  c.safety.mode = sim::SafetyMode::Off;
  return c;
}
// The brake's stiffness and damping at a 1 ms step, scaled down for longer steps (a discrete PD on a
// 0.1 kg m^2 rotor stays well damped: K dt^2 / I = 0.02, B dt / I = 0.2).
constexpr double kBrakeStiffness = 2000.0;  // N m / rad
constexpr double kBrakeDamping = 20.0;      // N m s / rad
}  // namespace

DrivePlant::DrivePlant(sim::SimConfig c, const sim::VectorQ& q0) : arm_(bare_arm(c)) {
  arm_.reset(q0, sim::VectorQ::Zero());
  q_lock_ = q0;
  was_braked_.fill(true);
  publish();
}

void DrivePlant::publish() noexcept {
  const sim::Measurement& m = arm_.measurement();
  for (int j = 0; j < kJoints; ++j) motors_[static_cast<std::size_t>(j)].set_position(m.q(j));
}

sim::SimStatus DrivePlant::step() noexcept {
  sim::VectorQ g;
  iiwa14::gravity(arm_.q(), g);
  for (int j = 0; j < kJoints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const firmware::SimMotor& m = motors_[i];
    if (m.brake()) {
      if (!was_braked_[i]) q_lock_(j) = arm_.q()(j);  // the brake closes here
      const double r = 1e-3 / arm_.config().control_dt;
      const double hold = g(j) + kBrakeStiffness * r * r * (q_lock_(j) - arm_.q()(j)) - kBrakeDamping * r * arm_.v()(j);
      applied_(j) = std::clamp(hold, -iiwa14::kEffortLimit[i], iiwa14::kEffortLimit[i]);
    } else {
      applied_(j) = m.torque();
    }
    was_braked_[i] = m.brake();
  }
  const sim::SimStatus s = arm_.step(applied_);
  publish();
  return s;
}

}  // namespace sim
