// The deployable program's transports and their options: the FRI client (KUKA's controller over UDP)
// and the master of the CAN FD drive bus on SocketCAN.
#include <algorithm>
#include <cmath>
#include <fri/version.hpp>
#include <loop/fri_transport.hpp>
#include <loop/socketcan_transport.hpp>
#include <robots/registry.hpp>
#include <stdexcept>

#include "can_bus_config.hpp"
#include "program.hpp"

namespace iiwa_mpc {

namespace {

// --transport fri: binds UDP --port, waits for the robot's monitoring messages, answers each one.
class FriKind final : public TransportKindOf<FriKind> {
 public:
  const char* name() const noexcept override { return "fri"; }
  const char* help() const noexcept override { return "fri: FRI client over UDP (the robot sends, we answer)"; }
  void add_options(CLI::App& app) override {
    app.add_option("--fri-version", version_, "FRI version of the robot's controller (message layout and framing)")
        ->check(CLI::IsMember({"1.15", "2.5", "2.7"}))->capture_default_str();
    app.add_flag("--fri-detect-framing", c_.detect_framing,
                 "let the robot's first datagram decide bare (1.x/2.5) or framed (2.7) messages, and report it");
    app.add_option("--port", port_, "UDP port to bind (FRI client port of the robot's configuration)")
        ->check(CLI::Range(1, 65535))->capture_default_str();
    app.add_option("--bind", c_.bind_host, "local IPv4 address to bind")->capture_default_str();
    app.add_option("--velocity-cutoff-hz", c_.velocity_cutoff_hz,
                   "FRI: low-pass cutoff of the joint-velocity estimate (0 = raw difference)")
        ->check(CLI::Range(0.0, 1e5))->capture_default_str();
  }
  // The iiwa only (FRI is KUKA's): any other robot, of any joint count, is refused naming why.
  template <int N>
  std::unique_ptr<loop::generic::Transport<N>> make_for(const control::generic::TaskConfig<N>& task,
                                                        const task::ConfigDocument&) const {
    if (task.robot != nullptr && task.robot->name != "iiwa14")
      throw std::invalid_argument("--transport fri: FRI is KUKA's controller interface, for the iiwa; robot '" +
                                  task.robot->name + "' runs over --transport can");
    if constexpr (N == 7) {
      loop::FriTransportConfig c = c_;
      c.port = static_cast<std::uint16_t>(port_);
      fri::parse_version(version_, c.version);  // checked by the option parser
      c.phase.rx_window_ns = std::llround(0.5e9 * task.control_period_s);
      return std::make_unique<loop::FriTransport>(c);
    } else {
      throw std::invalid_argument("--transport fri: the iiwa has 7 joints, this controller " + std::to_string(N));
    }
  }

 private:
  loop::FriTransportConfig c_;
  std::string version_ = "1.15";
  int port_ = 30200;
};

// --transport can: the CANopen master of the robot's CiA 402 drives (one per joint: seven for the iiwa and
// the Panda, six for the UR5)
// on a SocketCAN CAN FD interface; the wire carries the whole torque (no gravity added by the drives).
class CanKind final : public TransportKindOf<CanKind> {
 public:
  const char* name() const noexcept override { return "can"; }
  const char* help() const noexcept override { return "can: master of the CiA 402 drive bus"; }
  void add_options(CLI::App& app) override;
  template <int N>
  std::unique_ptr<loop::generic::Transport<N>> make_for(const control::generic::TaskConfig<N>& task,
                                                        const task::ConfigDocument& doc) const;

 private:
  loop::CanTransportConfig c_;
  std::string log_path_;
  std::string bus_config_;
  double heartbeat_timeout_ms_ = 0.0;  // 0: the producer time + 10 periods
};

void CanKind::add_options(CLI::App& app) {
  app.add_option("--can-if", c_.interface, "CAN: SocketCAN interface (CAN FD, MTU 72)")->capture_default_str();
  app.add_option("--can-log", log_path_, "CAN: log every frame in candump -L format (a non-real-time thread)");
  app.add_option("--can-bus-config", bus_config_,
                 "CAN: the bus configuration file (expected identity per node, the PDO layout; apps/README.md)");
  app.add_option("--can-heartbeat-ms", c_.heartbeat_ms, "CAN: the drives' heartbeat producer time (0x1017)")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--can-heartbeat-timeout-ms", heartbeat_timeout_ms_,
                 "CAN: the master's heartbeat consumer time (default: the producer time + 10 periods)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--can-watchdog-cycles", c_.watchdog_cycles, "CAN: periods without a command before a drive faults (0x2000)")
      ->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--can-feedback-timeout", c_.feedback_timeout_cycles,
                 "CAN: consecutive SYNCs without a drive's feedback before it is lost (every drive quick-stops)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--can-rx-window", c_.rx_window, "CAN: feedback is waited for until the deadline + this fraction of the period")
      ->check(CLI::Range(0.05, 0.95))->capture_default_str();
  app.add_option("--can-quick-stop-damping", c_.quick_stop_damping, "CAN: the drives' damped stop D, N m s/rad (0x2001)")
      ->check(CLI::Range(0.0, 1000.0))->capture_default_str();
}

// The bus from the robot the task is for (robots/registry.hpp: one node per joint, its names, its URDF
// effort limits the drives must report as their rated torque), the options and the task: the SYNC
// period, the guard's torque limits and rate limit. A robot of another joint count than the controller's N
// is refused (std::invalid_argument naming both), as is a bus the master cannot run (can::check_config).
template <int N>
std::unique_ptr<loop::generic::Transport<N>> CanKind::make_for(const control::generic::TaskConfig<N>& task,
                                                               const task::ConfigDocument&) const {
  const robots::Robot& robot = task.robot != nullptr ? *task.robot : robots::iiwa14();
  if (robot.dof != N)
    throw std::invalid_argument("--transport can: robot '" + robot.name + "' has " + std::to_string(robot.dof) +
                                " drives; this controller is built for " + std::to_string(N) + " joints");
  loop::CanTransportConfig c = c_;
  c.robot = robot.name;
  c.drives = robot.dof;
  if (!bus_config_.empty()) read_can_bus_config_file(bus_config_, c);  // throws naming the file and key
  c.period_s = task.control_period_s;
  c.heartbeat_timeout_ms = heartbeat_timeout_ms_ > 0 ? heartbeat_timeout_ms_ : c.heartbeat_ms + 10e3 * task.control_period_s;
  c.torque_rate_limit = task.guard.torque_rate_limit;
  for (std::size_t j = 0; j < static_cast<std::size_t>(robot.dof); ++j) {
    c.joint_names[j] = robot.joint_names[j];
    c.rated_torque_nm[j] = robot.arm<N>().limits.effort[j];
    c.max_torque_nm[j] = std::min(robot.arm<N>().limits.effort[j], task.guard.torque_limit(static_cast<int>(j)));
  }
  std::string error;
  if (!can::check_config(c, error)) throw std::invalid_argument("--transport can: " + error);
  return std::make_unique<loop::generic::SocketCanTransport<N>>(c, log_path_);
}

}  // namespace

ProgramSpec deployable_program(const char* name, std::string description) {
  ProgramSpec spec;
  spec.name = name;
  spec.description = std::move(description);
  spec.transports.push_back(std::make_unique<FriKind>());
  spec.transports.push_back(std::make_unique<CanKind>());
  return spec;
}

}  // namespace iiwa_mpc
