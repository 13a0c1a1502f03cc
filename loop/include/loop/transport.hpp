// The transport: how the control loop reaches the robot. One interface, one implementation per way
// of reaching an arm: FRI over UDP (loop/fri_transport.hpp: the KUKA controller, which adds
// gravity itself), the simulated arm in-process (loop/sim_transport.hpp), a CAN FD bus of drives.
//
// Its life: describe_start() (what start() waits for, for the program's start-up line), start() (open
// the link, wait for the robot's first measurement), describe() (what it found), then per cycle
// receive() once (the measurement of this cycle, or none, or the link is lost) and send() at most once
// (the command for the wire, after the command guard), then stop() (bring the robot to rest, release
// the link) and report(). The transport knows its session: whether the robot accepts torque commands
// now (may_command), what state the session is in, whether the robot paces the loop, and it counts
// its own errors. Everything called in the loop is noexcept and allocation-free; the calls before and
// after the loop are not. Generic over the arm's joint count N (namespace generic; the names without N are
// the 7-joint ones).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <control/controller.hpp>
#include <cstdint>
#include <string>

namespace loop {

namespace generic {

template <int N>
struct Measurement {
  using VectorQ = solver::generic::VectorQ<N>;
  std::int64_t t_ns = 0;      // robot time of the measurement, ns since the first one (exact)
  double t = 0.0;             // the same in s (what the controller's time-varying task reads)
  control::generic::JointState<N> x;  // measured q; measured or estimated v
  VectorQ tau_measured = VectorQ::Zero();
};

}  // namespace generic

enum class RxStatus : std::uint8_t {
  Fresh,  // a new measurement for this cycle (Measurement filled)
  None,   // nothing new this cycle (late or missing): nothing is sent
  Lost,   // the link or session is gone (timeout): the robot is on its own safe reaction
};
const char* to_string(RxStatus s) noexcept;

// What every transport counts (its report adds its own detail).
struct TransportCounters {
  std::uint64_t received = 0;     // measurements (datagrams, frames) read
  std::uint64_t accepted = 0;     // fresh measurements handed to the loop
  std::uint64_t sent = 0;         // commands or answers put on the wire
  std::uint64_t commands = 0;     // of which carried a torque
  std::uint64_t lost = 0;         // measurements the robot sent that never arrived
  std::uint64_t late = 0;
  std::uint64_t malformed = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t cycles_without_measurement = 0;
  std::uint64_t safety_stops = 0;  // the robot stopped the arm (a limit violated): it no longer accepts commands
};

namespace generic {

template <int N>
class Transport {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using Measurement = generic::Measurement<N>;
  virtual ~Transport() = default;
  virtual const char* name() const noexcept = 0;

  // Before start(): what it is about to wait for, e.g. "the robot's monitoring messages on UDP port 30200".
  virtual std::string describe_start() const = 0;
  // Before the loop: open the link and wait up to timeout_s (< 0: forever) for the robot's first
  // measurement. false + error (naming the problem) on failure.
  virtual bool start(double timeout_s, Measurement& first, std::string& error) = 0;
  // After start(): the robot and the session it found, e.g. "robot at 127.0.0.1:30201, session ...".
  virtual std::string describe() const = 0;

  // This cycle's measurement (the cycle's deadline is given for a transport that waits for it).
  virtual RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept = 0;
  // The command for the wire (the guard's output: tau - g where the robot adds gravity itself).
  // Answers the measurement of this cycle; returns true when a torque command went out (false: an
  // answer without torque because the session does not accept torques now, or a send error).
  virtual bool send(const VectorQ& tau_wire) noexcept = 0;

  // Does the robot add g(q) to the command (FRI), or does the wire carry the whole torque (drives)?
  virtual bool robot_adds_gravity() const noexcept = 0;
  // Is the robot a real-time peer that sets the loop's pace (FRI, the drive bus: a run that it never
  // let command has failed), or an arm that waits for each command (the in-process simulation: cycles
  // may also run back to back)?
  virtual bool paced_by_robot() const noexcept = 0;
  // Does the robot accept torque commands now?
  virtual bool may_command() const noexcept = 0;
  // Session state for the log (transport-specific code, e.g. FRI's ESessionState) and its name.
  virtual std::uint8_t state_code() const noexcept = 0;
  virtual const char* state_name() const noexcept = 0;
  // The shift the loop's schedule should take after this cycle (a transport phase-locked to the robot).
  virtual std::int64_t phase_correction_ns() const noexcept { return 0; }
  virtual TransportCounters counters() const noexcept = 0;

  // After the loop: bring the robot to rest and release the link (the drive bus: shutdown, brakes on).
  // Idempotent; a transport with nothing to do keeps the default.
  virtual void stop() noexcept {}
  // After stop(): the transport's report sections (e.g. "messages", "session"), added to `report`.
  virtual void report(nlohmann::json& report) const = 0;
};

}  // namespace generic

// The 7-joint names.
using control::VectorQ;
using Measurement = generic::Measurement<7>;
using Transport = generic::Transport<7>;

}  // namespace loop
