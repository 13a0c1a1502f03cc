#include "sim/robot_sim.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <iterator>
#include <safety/damped_hold.hpp>
#include <stdexcept>

namespace sim {

const char* to_string(SimStatus s) noexcept {
  static constexpr const char* kNames[] = {"ok", "invalid config", "invalid state or command",
                                           "non-finite state (integration diverged)"};  // in enumerator order
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

namespace generic {

template <int N>
std::string RobotSim<N>::validate(const SimConfig& c) {
  if (!(c.control_dt > 0.0) || !std::isfinite(c.control_dt)) return "control_dt must be positive";
  if (c.substeps < 1 || c.substeps > 1000) return "substeps must be in [1, 1000]";
  if (!(c.position_noise >= 0.0) || !std::isfinite(c.position_noise)) return "position_noise must be >= 0";
  if (!(c.velocity_noise >= 0.0) || !std::isfinite(c.velocity_noise)) return "velocity_noise must be >= 0";
  if (!(c.encoder_resolution >= 0.0) || !std::isfinite(c.encoder_resolution)) return "encoder_resolution must be >= 0";
  if (!(c.hold_damping >= 0.0) || !std::isfinite(c.hold_damping)) return "hold_damping must be >= 0";
  if (c.command_delay_ticks < 0 || c.command_delay_ticks > kMaxDelayTicks)
    return "command_delay_ticks must be in [0, " + std::to_string(kMaxDelayTicks) + "]";
  if (std::string why = generic::validate(c.plant); !why.empty()) return "plant." + why;
  if (!(c.safety.braking_damping > 0.0) || !std::isfinite(c.safety.braking_damping))
    return "safety.braking_damping must be > 0";
  if (!(c.safety.standstill_velocity > 0.0) || !std::isfinite(c.safety.standstill_velocity))
    return "safety.standstill_velocity must be > 0";
  return {};
}

namespace {
template <int N>
const robots::Robot& arm_of(const SimConfig<N>& c) {
  if (c.robot) return *c.robot;
  if constexpr (N != 7) throw std::invalid_argument("sim config: no robot (the default, the iiwa 14, has 7 joints)");
  return robots::iiwa14();
}
}  // namespace

template <int N>
RobotSim<N>::RobotSim(const SimConfig& c)
    : cfg_(c),
      robot_(&arm_of(c)),
      model_(robot_->arm<N>().model),
      safety_(c.safety, robot_->arm<N>().limits),
      rng_(c.seed) {
  const std::string why = validate(c);
  if (!why.empty()) throw std::invalid_argument("sim config: " + why);
  if (!model_)
    throw std::invalid_argument("sim config: robot '" + robot_->name + "' has " + std::to_string(robot_->dof) +
                                " joints, no " + std::to_string(N) + "-joint model");
  reset(VectorQ::Zero(), VectorQ::Zero());
}

template <int N>
SimStatus RobotSim<N>::reset(const VectorQ& q, const VectorQ& v) noexcept {
  if (!q.allFinite() || !v.allFinite()) return SimStatus::InvalidState;
  q_ = q;
  v_ = v;
  t_ = 0.0;
  ticks_ = 0;
  for (VectorQ& d : delayed_) d.setZero();
  delay_head_ = 0;
  meas_.tau_motor.setZero();
  safety_.reset();
  measure();
  return SimStatus::Ok;
}

template <int N>
void RobotSim<N>::motor_torque(const VectorQ& tau_cmd, VectorQ& tau) const noexcept {
  tau = tau_cmd;
  if (cfg_.gravity_compensation) {
    VectorQ g;
    model_->gravity(q_, g);
    if (cfg_.plant.kuka_gravity_scale != 1.0) g *= cfg_.plant.kuka_gravity_scale;  // the robot's own model
    tau += g;
  }
  if (cfg_.saturate) {
    for (int i = 0; i < N; ++i) {
      const double lim = robot_->arm<N>().limits.effort[static_cast<size_t>(i)];
      tau[i] = std::fmin(lim, std::fmax(-lim, tau[i]));
    }
  }
}

template <int N>
void RobotSim<N>::acceleration(const VectorQ& q, const VectorQ& v, const VectorQ& tau, double t, VectorQ& a) const noexcept {
  VectorQ total = tau;
  if (push_.duration > 0.0 && t >= push_.start && t < push_.start + push_.duration) {
    solver::Vector3 p;
    solver::generic::Matrix6Q<N> J;
    model_->ee_jacobian(q, p, J);
    total.noalias() += J.template topRows<3>().transpose() * push_.force;
  }
  if (cfg_.plant.has_friction())
    for (int j = 0; j < N; ++j) total[j] += friction_torque(cfg_.plant, j, v[j]);
  if (cfg_.plant.changes_inertia()) {
    plant_acceleration(q, v, total, a);
  } else {
    model_->forward_dynamics(q, v, total, a);
  }
}

// a = M_plant^-1 (tau - s nle(q, v)), M_plant = s (M - A_model) + A_plant (inertia linear in the parameters).
template <int N>
void RobotSim<N>::plant_acceleration(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& a) const noexcept {
  const double s = cfg_.plant.link_inertia_scale;
  solver::generic::MatrixQ<N> M;
  model_->mass_matrix(q, M);
  VectorQ h;
  model_->nonlinear_effects(q, v, h);
  M *= s;
  for (int j = 0; j < N; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const double rotor = cfg_.plant.armature ? (*cfg_.plant.armature)[i] : robot_->arm<N>().armature[i];
    M(j, j) += rotor - s * robot_->arm<N>().armature[i];
  }
  a = M.llt().solve(tau - s * h);
}

// The command applied this tick is the one received command_delay_ticks ago (zero before that).
template <int N>
void RobotSim<N>::delay(VectorQ& tau_cmd) noexcept {
  const int d = cfg_.command_delay_ticks;
  if (d == 0) return;
  std::swap(tau_cmd, delayed_[static_cast<std::size_t>(delay_head_)]);
  delay_head_ = (delay_head_ + 1) % d;
}

template <int N>
SimStatus RobotSim<N>::step(const VectorQ& tau_cmd_in) noexcept {
  SimStatus status = SimStatus::Ok;
  VectorQ tau_cmd = tau_cmd_in;
  safety_.check_command(tau_cmd, ticks_, t_);
  if (!tau_cmd.allFinite()) {
    safety::damped_hold(v_, cfg_.hold_damping, tau_cmd);
    status = SimStatus::InvalidState;
  }
  delay(tau_cmd);
  if (safety_.stopped()) {  // the stop: brake (gravity compensated), then the brakes hold the arm
    VectorQ g;
    model_->gravity(q_, g);
    safety_.braking_torque(v_, g, tau_cmd);
    for (VectorQ& d : delayed_) d.setZero();
  }

  // The motor torque is held over the tick (zero-order hold), as the drives do between commands;
  // gravity compensation and saturation are evaluated at the start of the tick.
  VectorQ tau;
  motor_torque(tau_cmd, tau);
  if (safety_.brakes_closed()) {
    v_.setZero();  // drives off, brakes closed: the arm does not move (the joints' torque sensors see g)
  } else {
    integrate(tau);
  }
  t_ = static_cast<double>(++ticks_) * cfg_.control_dt;
  meas_.tau_motor = tau;
  for (int i = 0; i < N; ++i) meas_.tau_motor[i] += cfg_.plant.torque_offset[static_cast<std::size_t>(i)];
  if (!q_.allFinite() || !v_.allFinite()) return SimStatus::NonFinite;
  safety_.check_state(q_, v_, ticks_, t_);
  safety_.update_brakes(v_, ticks_);
  measure();
  return status;
}

template <int N>
void RobotSim<N>::integrate(const VectorQ& tau) noexcept {
  const double h = cfg_.control_dt / cfg_.substeps;
  for (int k = 0; k < cfg_.substeps; ++k) {
    const double t = t_ + k * h;
    if (cfg_.integrator == Integrator::RK4) {
      VectorQ a1, a2, a3, a4;
      acceleration(q_, v_, tau, t, a1);
      const VectorQ q2 = q_ + 0.5 * h * v_, v2 = v_ + 0.5 * h * a1;
      acceleration(q2, v2, tau, t + 0.5 * h, a2);
      const VectorQ q3 = q_ + 0.5 * h * v2, v3 = v_ + 0.5 * h * a2;
      acceleration(q3, v3, tau, t + 0.5 * h, a3);
      const VectorQ q4 = q_ + h * v3, v4 = v_ + h * a3;
      acceleration(q4, v4, tau, t + h, a4);
      q_ += h / 6.0 * (v_ + 2.0 * v2 + 2.0 * v3 + v4);
      v_ += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    } else {
      VectorQ a;
      acceleration(q_, v_, tau, t, a);
      v_ += h * a;
      q_ += h * v_;
    }
  }
}

template <int N>
void RobotSim<N>::measure() noexcept {
  VectorQ qm = q_;
  for (int i = 0; i < N; ++i) {
    if (cfg_.position_noise > 0.0) qm[i] += cfg_.position_noise * normal_(rng_);
    if (cfg_.encoder_resolution > 0.0) qm[i] = cfg_.encoder_resolution * std::round(qm[i] / cfg_.encoder_resolution);
  }
  meas_.v = v_;
  if (cfg_.plant.torque_noise > 0.0)
    for (int i = 0; i < N; ++i) meas_.tau_motor[i] += cfg_.plant.torque_noise * normal_(rng_);
  if (cfg_.velocity_noise > 0.0)
    for (int i = 0; i < N; ++i) meas_.v[i] += cfg_.velocity_noise * normal_(rng_);
  meas_.q = qm;
  meas_.t = t_;
}

#define SIM_ROBOT(n) template class RobotSim<n>;
SOLVER_JOINT_COUNTS(SIM_ROBOT)
#undef SIM_ROBOT

}  // namespace generic

}  // namespace sim
