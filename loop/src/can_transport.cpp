// The drive bus as a loop::Transport (can_transport.hpp): the master's arrays <-> the loop's types.
#include "loop/can_transport.hpp"

#include <cmath>

namespace loop::generic {

template <int N>
void CanTransport<N>::to_measurement(const can::BusState& s, Measurement& m) noexcept {
  m.t = s.t;
  for (int j = 0; j < N; ++j) {  // start() refused a bus of another size
    const auto k = static_cast<std::size_t>(j);
    m.x.q(j) = s.q[k];
    m.x.v(j) = s.v[k];
    m.tau_measured(j) = s.tau[k];
  }
}

template <int N>
bool CanTransport<N>::start(double timeout_s, Measurement& first, std::string& error) {
  if (master_.drives() != N) {
    error = "the drive bus of " + master_.config().robot + " has " + std::to_string(master_.drives()) +
            " drives; this controller is built for " + std::to_string(N) + " joints (one drive per joint)";
    return false;
  }
  can::BusState s;
  const bool ok = master_.start(timeout_s, s, error);
  if (ok) to_measurement(s, first);
  return ok;
}

template <int N>
RxStatus CanTransport<N>::receive(std::int64_t deadline_ns, Measurement& m) noexcept {
  can::BusState s;
  if (master_.receive(deadline_ns, s) != can::CycleStatus::Fresh) return RxStatus::Lost;
  to_measurement(s, m);
  return RxStatus::Fresh;
}

template <int N>
bool CanTransport<N>::send(const VectorQ& tau_wire) noexcept {
  can::JointTorques tau{};
  for (int j = 0; j < N; ++j) tau[static_cast<std::size_t>(j)] = tau_wire(j);
  return master_.send(tau);
}

template <int N>
TransportCounters CanTransport<N>::counters() const noexcept {
  const CanCounters& c = master_.can_counters();
  TransportCounters t;
  t.received = c.frames_received;
  t.accepted = c.cycles - c.cycles_without_feedback;
  t.sent = c.frames_sent;
  t.commands = c.commands_sent;
  t.lost = c.lost;
  t.late = c.late;
  t.malformed = c.malformed + c.unknown_id + c.unknown_node;
  t.send_errors = c.send_errors;
  t.cycles_without_measurement = c.cycles_without_feedback;
  return t;
}

#define LOOP_CAN_TRANSPORT(N) template class CanTransport<N>;
SOLVER_JOINT_COUNTS(LOOP_CAN_TRANSPORT)
#undef LOOP_CAN_TRANSPORT

}  // namespace loop::generic
