// The drive bus as a loop::Transport: a thin adapter around the CANopen master can::Master
// (can/master.hpp: start-up, NMT, SDO client, PDO configuration, heartbeat consumer, CiA 402 enable
// sequence, the cyclic SYNC / feedback / command and every fault reaction), as loop/fri_transport is
// around fri/'s session. It turns the master's per-joint arrays into the loop's Measurement and the
// loop's torque vector into the master's, and writes the report sections (can_report.cpp). On this bus
// no robot controller adds gravity: the command is the whole torque (robot_adds_gravity() is false).
// Generic over the controller's joint count N (namespace generic, instantiated for SOLVER_JOINT_COUNTS;
// the name without N is the 7-joint one): start() refuses a bus whose drive count is not N.
#pragma once

#include <can/master.hpp>
#include <loop/transport.hpp>
#include <string>

namespace loop {

// The master's types under the loop's names (the configuration the programs fill in).
using CanTransportConfig = can::MasterConfig;
using CanLayout = can::Layout;
using CanStop = can::MasterStop;
using CanCounters = can::MasterCounters;
using CanStopEvent = can::StopEvent;
using DriveView = can::DriveView;

// The report sections of a bus master: "can" (counters, bus load, quantisation, the stop), "drives" and
// "session" (can_report.cpp).
void report_bus(const can::Master& master, nlohmann::json& report);

namespace generic {

template <int N>
class CanTransport final : public Transport<N> {
 public:
  using Measurement = generic::Measurement<N>;
  using VectorQ = solver::generic::VectorQ<N>;
  CanTransport(const CanTransportConfig& c, can::Port& port) : master_(c, port) {}

  // The bus: no robot controller adds gravity (the wire carries the whole torque); SYNC sets the pace.
  const char* name() const noexcept override { return "can"; }
  bool robot_adds_gravity() const noexcept override { return false; }
  bool paced_by_robot() const noexcept override { return true; }

  std::string describe_start() const override { return master_.describe_start(); }
  bool start(double timeout_s, Measurement& first, std::string& error) override;
  std::string describe() const override { return master_.describe(); }
  RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override;
  bool send(const VectorQ& tau_wire) noexcept override;
  bool may_command() const noexcept override { return master_.may_command(); }
  std::uint8_t state_code() const noexcept override { return static_cast<std::uint8_t>(master_.phase()); }
  const char* state_name() const noexcept override { return master_.state_name(); }
  TransportCounters counters() const noexcept override;
  void report(nlohmann::json& report) const override { report_bus(master_, report); }
  void stop() noexcept override { master_.stop(); }

  const can::Master& master() const noexcept { return master_; }
  const CanCounters& can_counters() const noexcept { return master_.can_counters(); }
  const CanTransportConfig& config() const noexcept { return master_.config(); }
  const DriveView& drive(int node) const noexcept { return master_.drive(node); }
  const CanStopEvent& stop_event() const noexcept { return master_.stop_event(); }
  bool stopped() const noexcept { return master_.stopped(); }

 private:
  static void to_measurement(const can::BusState& s, Measurement& m) noexcept;

  can::Master master_;
};

}  // namespace generic

using CanTransport = generic::CanTransport<7>;

}  // namespace loop
