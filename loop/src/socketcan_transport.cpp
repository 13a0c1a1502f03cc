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

CanTransportConfig with_log(CanTransportConfig c, SocketCanLink& link) {
  c.log = link.log_path.empty() ? nullptr : &link.ring;
  return c;
}

namespace generic {

template <int N>
bool SocketCanTransport<N>::start(double timeout_s, Measurement& first, std::string& error) {
  if (!port.open(interface.c_str(), nullptr, 0, true)) {
    error = port.error();
    return false;
  }
  if (!log_path.empty() && !log.start(error)) return false;
  return ForwardingTransport<N>::start(timeout_s, first, error);
}

template <int N>
void SocketCanTransport<N>::stop() noexcept {
  ForwardingTransport<N>::stop();
  log.stop();
}

template <int N>
void SocketCanTransport<N>::report(nlohmann::json& j) const {
  ForwardingTransport<N>::report(j);
  if (log_path.empty()) return;
  j["can"]["log"] = {{"file", log_path}, {"format", "candump -L"}, {"written", log.written()}, {"dropped", ring.drops()}};
}

#define LOOP_SOCKETCAN_TRANSPORT(N) template class SocketCanTransport<N>;
SOLVER_JOINT_COUNTS(LOOP_SOCKETCAN_TRANSPORT)
#undef LOOP_SOCKETCAN_TRANSPORT

}  // namespace generic

}  // namespace loop
