// The simulated arm (the iiwa 14 unless SimConfig::robot names another of robots/registry.hpp): the true
// rigid-body dynamics (the robot's generated ABA through its RobotModel, armature included)
// integrated with RK4 (or semi-implicit Euler) at `substeps` internal steps per control tick,
// with the KUKA controller's behaviour on the robot side:
//   tau_motor = sat(tau_cmd + g(q)) + J^T F_push      (gravity compensated inside the robot,
//                                                      Kleff et al. eq. 17-18; URDF effort limits)
// and what a real arm's measurements look like: Gaussian noise and encoder quantisation of the
// positions, noise on the reported velocity, an optional I/O delay of the command (ticks). How the
// true arm differs from the model (friction, link and rotor inertia, KUKA's gravity model, torque
// sensor offset and noise) is SimConfig::plant (sim/plant.hpp); its default changes nothing. (A loop
// that estimates the velocity from the positions, as an FRI client must, does so itself with
// control::VelocityEstimator.) The robot's own reaction to a non-finite command is the damped hold
// (safety/damped_hold.hpp). The robot's safety controller (sim/safety_monitor.hpp, SimConfig::safety)
// checks every command and the state after every tick against the URDF limits; in Enforce mode a
// violation stops the arm (braking, then the brakes hold: every later command is ignored) until
// reset(); in Observe mode it only counts the would-be stops. Time is the tick count times control_dt.
// Deterministic for a given seed. No allocation after construction. Generic over the arm's joint count N
// (namespace generic; the names without N are the 7-joint ones).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <robots/registry.hpp>
#include <string>

#include "sim/plant.hpp"
#include "sim/safety_monitor.hpp"

namespace sim {

enum class Integrator { RK4, SemiImplicitEuler };

inline constexpr int kMaxDelayTicks = 64;

namespace generic {

template <int N>
struct SimConfig {
  double control_dt = 1e-3;         // s, one control tick
  int substeps = 10;                // internal integration steps per tick (10 -> 10 kHz at 1 kHz)
  Integrator integrator = Integrator::RK4;
  bool gravity_compensation = true; // the robot adds g(q) to every command, like the KUKA controller
  bool saturate = true;             // clamp the motor torque to the URDF effort limits
  double position_noise = 0.0;      // rad, standard deviation of the measured joint positions
  double encoder_resolution = 0.0;  // rad, quantisation step of the measured positions (0: none)
  double velocity_noise = 0.0;      // rad/s, standard deviation of the reported velocity
  int command_delay_ticks = 0;      // [0, kMaxDelayTicks]: the command acts this many ticks later
  double hold_damping = 5.0;        // Nm s/rad: the robot's damped hold -D v for a non-finite command
  std::uint64_t seed = 1;
  SafetyConfig safety;              // limits enforced (default), observed or off (braking_damping: the
                                    // robot's robots::SimSettings for a program's arm)
  const robots::Robot* robot = nullptr;  // the simulated arm (robots/registry.hpp, dof N); nullptr: the iiwa 14
  std::string plant_name = "ideal"; // the preset the plant came from (reports)
  PlantConfig<N> plant;             // how the arm differs from the model (sim/plant.hpp); default: not at all
};

}  // namespace generic

// A force on the end-effector origin (world frame) during [start, start + duration).
struct Push {
  double start = 0.0;
  double duration = 0.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

namespace generic {

template <int N>
struct Measurement {
  using VectorQ = solver::generic::VectorQ<N>;
  double t = 0.0;      // s
  VectorQ q;           // measured joint positions
  VectorQ v;           // estimated joint velocities
  VectorQ tau_motor;   // joint torque over the last tick as the torque sensors report it (incl. gravity
                       // compensation; plus the plant's sensor offset and noise)
};

}  // namespace generic

enum class SimStatus { Ok, InvalidConfig, InvalidState, NonFinite };
const char* to_string(SimStatus s) noexcept;

namespace generic {

template <int N>
class RobotSim {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using SimConfig = generic::SimConfig<N>;
  using Measurement = generic::Measurement<N>;
  using SafetyMonitor = generic::SafetyMonitor<N>;

  // Check a config; empty string if valid, else the reason naming the field.
  static std::string validate(const SimConfig& c);

  // Throws std::invalid_argument on an invalid config or a robot without an N-joint model.
  explicit RobotSim(const SimConfig& c);

  // Puts the arm at (q, v) at t = 0; clears the filters and the command queue.
  SimStatus reset(const VectorQ& q, const VectorQ& v) noexcept;

  // Applies tau_cmd (gravity NOT included: the robot adds it) for one control tick.
  // A non-finite command is replaced by a damped hold (-hold_damping v, plus the robot's own
  // gravity compensation) and reported as InvalidState; a diverging integration as NonFinite.
  // A safety-stopped arm ignores tau_cmd (it brakes, then its brakes hold it).
  SimStatus step(const VectorQ& tau_cmd) noexcept;

  void set_push(const Push& p) noexcept { push_ = p; }

  const Measurement& measurement() const noexcept { return meas_; }
  const VectorQ& q() const noexcept { return q_; }   // true state
  const VectorQ& v() const noexcept { return v_; }
  double time() const noexcept { return t_; }
  const SimConfig& config() const noexcept { return cfg_; }
  const SafetyMonitor& safety() const noexcept { return safety_; }
  const robots::Robot& robot() const noexcept { return *robot_; }
  bool safety_stopped() const noexcept { return safety_.stopped(); }
  long ticks() const noexcept { return ticks_; }

 private:
  void motor_torque(const VectorQ& tau_cmd, VectorQ& tau) const noexcept;
  void acceleration(const VectorQ& q, const VectorQ& v, const VectorQ& tau, double t, VectorQ& a) const noexcept;
  void measure() noexcept;
  void integrate(const VectorQ& tau) noexcept;
  void delay(VectorQ& tau_cmd) noexcept;
  void plant_acceleration(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& a) const noexcept;

  SimConfig cfg_;
  const robots::Robot* robot_;
  const solver::generic::RobotModel<N>* model_;
  Push push_;
  VectorQ q_, v_;
  double t_ = 0.0;
  long ticks_ = 0;
  std::array<VectorQ, kMaxDelayTicks> delayed_;  // the commands in flight (command_delay_ticks of them)
  int delay_head_ = 0;
  Measurement meas_;
  SafetyMonitor safety_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace generic

// The 7-joint names.
using solver::VectorQ;
using SimConfig = generic::SimConfig<7>;
using Measurement = generic::Measurement<7>;
using RobotSim = generic::RobotSim<7>;

}  // namespace sim
