// The simulated arm in-process as a loop::Transport (bring-up without a robot, the simulated closed
// loop of iiwa-sim and the tests): receive() reads the simulator's measurement (always fresh: the
// simulator waits for the command), send() applies the command for one control period (the robot
// side adds gravity when the simulator is configured as the KUKA controller is: SimConfig::
// gravity_compensation). The velocity is the simulator's, or estimated from the measured positions by
// the same estimator the FRI client uses when velocity_cutoff_hz > 0. The simulated robot enforces
// its limits as KUKA's controller does (sim/safety_monitor.hpp, in the robot's SimConfig::safety):
// after a safety stop it refuses commands (may_command() false, send() applies nothing: the arm
// brakes and its brakes hold it; state "safety_stop"), counted in TransportCounters::safety_stops.
// Allocation-free after construction.
#pragma once

#include <control/velocity_estimator.hpp>
#include <loop/transport.hpp>
#include <nlohmann/json_fwd.hpp>
#include <sim/robot_sim.hpp>

namespace loop {

// The robot's safety section of a report: {mode, stopped, stops, violations, violations_by_limit,
// violation_ticks, stop, first_violation, last_violation, brakes_closed_t, definition}; an event is
// {tick, t, joint (the robot's joint name, e.g. A1..A7), limit_kind, value, limit, ratio}. Used by every
// program with a simulated arm.
nlohmann::json safety_report(const sim::SafetyCounters& c, sim::SafetyMode mode, bool stopped, double control_dt,
                             const robots::Robot& robot = robots::iiwa14());
template <int N>
nlohmann::json safety_report(const sim::generic::SafetyMonitor<N>& s, double control_dt,
                             const robots::Robot& robot = robots::iiwa14());

namespace generic {

// Of an N-joint arm.
template <int N>
class SimTransport final : public Transport<N> {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using Measurement = generic::Measurement<N>;
  // `robot` is reset to (q0, v0) by start(); it must outlive the transport.
  SimTransport(sim::generic::RobotSim<N>& robot, const control::generic::JointState<N>& x0,
               double velocity_cutoff_hz = 0.0) noexcept
      : robot_(robot), x0_(x0), velocity_(velocity_cutoff_hz), estimate_(velocity_cutoff_hz > 0.0) {}

  const char* name() const noexcept override { return "sim"; }
  std::string describe_start() const override { return "the simulated arm (in-process)"; }
  bool start(double timeout_s, Measurement& first, std::string& error) override;
  std::string describe() const override { return "simulated arm, state " + std::string(state_name()); }
  RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override;
  bool send(const VectorQ& tau_wire) noexcept override;
  bool robot_adds_gravity() const noexcept override { return robot_.config().gravity_compensation; }
  bool paced_by_robot() const noexcept override { return false; }  // the arm waits for each command
  bool may_command() const noexcept override { return !robot_.safety_stopped(); }
  // As FRI's COMMANDING_ACTIVE (4), or MONITORING_WAIT (1) after a safety stop.
  std::uint8_t state_code() const noexcept override { return robot_.safety_stopped() ? 1 : 4; }
  const char* state_name() const noexcept override { return robot_.safety_stopped() ? "safety_stop" : "simulated"; }
  TransportCounters counters() const noexcept override {
    TransportCounters c = counters_;
    c.safety_stops = robot_.safety().counters().stops;
    return c;
  }
  void report(nlohmann::json& report) const override;

  std::uint64_t sim_faults() const noexcept { return sim_faults_; }  // steps that diverged

 private:
  sim::generic::RobotSim<N>& robot_;
  control::generic::JointState<N> x0_;
  control::generic::VelocityEstimator<N> velocity_;
  bool estimate_;
  TransportCounters counters_;
  std::uint64_t sim_faults_ = 0;
};

}  // namespace generic

using SimTransport = generic::SimTransport<7>;

}  // namespace loop
