// The drive bus on a Linux SocketCAN interface, as iiwa-mpc --transport can runs it: the SocketCAN port
// (can/socketcan.hpp), the bus master on it (can_transport.hpp) and, with a log path, every frame of the
// bus in can-utils' candump -L format (can/candump.hpp), pushed into a ring by the loop and written by a
// non-real-time thread. start() opens the interface and the log, then runs the master's start-up; stop()
// shuts the drives down (brakes on) and closes the log; report() adds the log's section (can.log).
// Generic over the controller's joint count N, as CanTransport (the name without N is the 7-joint one).
#pragma once

#include <can/candump.hpp>
#include <can/socketcan.hpp>
#include <memory>
#include <rt/log_writer.hpp>
#include <rt/spsc_ring.hpp>
#include <string>

#include "loop/can_transport.hpp"
#include "loop/forwarding_transport.hpp"

namespace loop {

// The link's resources, built before the master that uses them and destroyed after it.
struct SocketCanLink {
  SocketCanLink(const std::string& interface, const std::string& log_path);
  can::SocketCanPort port;
  std::string interface, log_path;
  rt::SpscRing<can::LoggedFrame> ring;
  rt::LogWriter<can::LoggedFrame> log;
};

// The configuration the master on the link gets: c with the link's log ring when it logs.
CanTransportConfig with_log(CanTransportConfig c, SocketCanLink& link);

namespace generic {

template <int N>
class SocketCanTransport final : private SocketCanLink, public ForwardingTransport<N> {
 public:
  using Measurement = generic::Measurement<N>;
  // c.interface is the SocketCAN interface; an empty log_path: no bus log.
  SocketCanTransport(CanTransportConfig c, const std::string& log_path)
      : SocketCanLink(c.interface, log_path),
        ForwardingTransport<N>(std::make_unique<CanTransport<N>>(with_log(c, *this), port)) {}

  bool start(double timeout_s, Measurement& first, std::string& error) override;
  void stop() noexcept override;
  void report(nlohmann::json& report) const override;
};

}  // namespace generic

using SocketCanTransport = generic::SocketCanTransport<7>;

}  // namespace loop
