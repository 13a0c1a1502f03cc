#include "loop/socketcan_transport.hpp"

#include <nlohmann/json.hpp>

namespace loop {

namespace {
constexpr std::size_t kLogRing = 1 << 16;  // frames: 16 per cycle, ~4 s of bus at 1 kHz
}

SocketCanLink::SocketCanLink(const std::string& ifname, const std::string& path)
    : interface(ifname),
      log_path(path),
      ring(path.empty() ? 2 : kLogRing),
      log(ring, path, "", [ifname](const can::LoggedFrame& r, std::string& line) {
        char buf[can::kCandumpLineMax];
        line.append(buf, can::format_candump(r.frame, ifname.c_str(), buf, sizeof buf));
      }) {}

namespace {
CanTransportConfig with_log(CanTransportConfig c, rt::SpscRing<can::LoggedFrame>* ring) {
  c.log = ring;
  return c;
}
}  // namespace

SocketCanTransport::SocketCanTransport(CanTransportConfig c, const std::string& log_path)
    : SocketCanLink(c.interface, log_path),
      ForwardingTransport(std::make_unique<CanTransport>(with_log(c, log_path.empty() ? nullptr : &ring), port)) {}

bool SocketCanTransport::start(double timeout_s, Measurement& first, std::string& error) {
  if (!port.open(interface.c_str(), nullptr, 0, true)) {
    error = port.error();
    return false;
  }
  if (!log_path.empty() && !log.start(error)) return false;
  return ForwardingTransport::start(timeout_s, first, error);
}

void SocketCanTransport::stop() noexcept {
  ForwardingTransport::stop();
  log.stop();
}

void SocketCanTransport::report(nlohmann::json& j) const {
  ForwardingTransport::report(j);
  if (log_path.empty()) return;
  j["can"]["log"] = {{"file", log_path}, {"format", "candump -L"}, {"written", log.written()}, {"dropped", ring.drops()}};
}

}  // namespace loop
