// The simulated arm in-process as a loop::Transport (bring-up without a robot, the simulated closed
// loop of iiwa-sim and the tests): receive() reads the simulator's measurement (always fresh: the
// simulator waits for the command), send() applies the command for one control period (the robot
// side adds gravity when the simulator is configured as the KUKA controller is: SimConfig::
// gravity_compensation). The velocity is the simulator's, or estimated from the measured positions by
// the same estimator the FRI client uses when velocity_cutoff_hz > 0. Allocation-free after
// construction.
#pragma once

#include <control/velocity_estimator.hpp>
#include <loop/transport.hpp>
#include <sim/robot_sim.hpp>

namespace loop {

class SimTransport final : public Transport {
 public:
  // `robot` is reset to (q0, v0) by start(); it must outlive the transport.
  SimTransport(sim::RobotSim& robot, const control::JointState& x0, double velocity_cutoff_hz = 0.0) noexcept
      : robot_(robot), x0_(x0), velocity_(velocity_cutoff_hz), estimate_(velocity_cutoff_hz > 0.0) {}

  const char* name() const noexcept override { return "sim"; }
  bool start(double timeout_s, Measurement& first, std::string& error) override;
  RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override;
  bool send(const VectorQ& tau_wire) noexcept override;
  bool robot_adds_gravity() const noexcept override { return robot_.config().gravity_compensation; }
  bool may_command() const noexcept override { return true; }
  std::uint8_t state_code() const noexcept override { return 4; }  // as FRI's COMMANDING_ACTIVE
  const char* state_name() const noexcept override { return "simulated"; }
  TransportCounters counters() const noexcept override { return counters_; }
  void report(nlohmann::json& report) const override;

  std::uint64_t sim_faults() const noexcept { return sim_faults_; }  // steps that diverged

 private:
  sim::RobotSim& robot_;
  control::JointState x0_;
  control::VelocityEstimator velocity_;
  bool estimate_;
  TransportCounters counters_;
  std::uint64_t sim_faults_ = 0;
};

}  // namespace loop
