// iiwa-fault-proxy: a fault-injecting UDP proxy between the robot (iiwa-robot-sim, or a KUKA controller)
// and the FRI client (iiwa-mpc), for the fault campaign (tools/faults/run_faults.py, `make faults`).
//
//   iiwa-robot-sim --client 127.0.0.1:ROBOT_PORT ...          (the robot sends to the proxy)
//   iiwa-fault-proxy --robot-port ROBOT_PORT --client 127.0.0.1:PORT --fault loss,p=0.05 --report p.json
//   iiwa-mpc --transport fri --port PORT ...                   (the client answers to the proxy)
//
// The robot sends to --robot-port; the proxy forwards each datagram to the client from a second socket
// (the client sees that socket as the robot: its address stays the same when the robot restarts, as a
// KUKA controller's does) and forwards the client's answers to the robot's address (the sender of the
// robot's latest datagram). The faults (tools/faults/impairment.hpp, --fault, repeatable) act in time
// windows counted from the first COMMANDING_ACTIVE message the proxy sees. The proxy decodes both
// directions in the FRI version given and measures what crosses it (tools/faults/wire_observer.hpp),
// plus what it did (per direction: forwarded, dropped, delayed, duplicated, reordered, corrupted,
// truncated; corrupted answers that still decode and changed a torque) and its own forwarding latency.
// It runs until --duration or SIGINT/SIGTERM and writes the JSON report. Exit codes: 0 ok, 2 bad
// options, 4 socket or output error.
#include <poll.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <fri/codec.hpp>
#include <fri/udp.hpp>
#include <fstream>
#include <iiwa14/dynamics.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <rt/clock.hpp>
#include <rt/latency_histogram.hpp>
#include <rt/report_json.hpp>
#include <rt/setup.hpp>
#include <shell/options.hpp>
#include <shell/parse.hpp>
#include <shell/report_file.hpp>
#include <shell/stop_signal.hpp>

#include "impairment.hpp"
#include "wire_observer.hpp"

namespace {

using nlohmann::json;
using shell::ExitCode;

struct Options {
  int robot_port = 0, client_side_port = 0;
  std::string client, fri_version = "1.15", report_path;
  std::vector<std::string> faults;
  shell::RunLength length;  // until interrupted
  shell::RealtimeOptions rt = proxy_realtime();
  double rate_hz = 1000;
  long long seed = 1;
  // The proxy's default set-up: above the robot and the controller (85), no /dev/cpu_dma_latency.
  static shell::RealtimeOptions proxy_realtime() {
    shell::RealtimeOptions r;
    r.priority = 85;
    r.dma_latency = false;
    return r;
  }
};

struct Packet {
  std::int64_t due_ns = 0, arrived_ns = 0;
  std::size_t len = 0;
  std::array<std::uint8_t, fri::kMaxDatagramSize + 64> bytes{};
  std::uint32_t seq = 0;  // r2c: the sequence as the client sees it
  fri::SessionState state = fri::SessionState::Idle;
  bool decoded = false;
};

struct DirCounters {
  std::uint64_t received = 0, forwarded = 0, dropped = 0, delayed = 0, duplicated = 0, reordered = 0, corrupted = 0,
                truncated = 0, send_errors = 0, oversized = 0;
  json to_json() const {
    return {{"received", received},     {"forwarded", forwarded}, {"dropped", dropped},       {"delayed", delayed},
            {"duplicated", duplicated}, {"reordered", reordered}, {"corrupted", corrupted},   {"truncated", truncated},
            {"send_errors", send_errors}, {"oversized", oversized}};
  }
};

// One direction: its faults' decisions, the FIFO of datagrams waiting for their time, the reorder slot.
struct Direction {
  faults::Impairment impair;
  std::deque<Packet> queue;
  bool holding = false;
  Packet held;
  DirCounters n;
  std::int64_t last_due_ns = 0;
  Direction(std::uint8_t d, std::uint64_t seed) : impair(d, seed) {}
};

class Proxy {
 public:
  Proxy(const Options& o, std::vector<faults::LinkFault> specs, fri::Version v)
      : o_(o), specs_(std::move(specs)), version_(v), t0_(rt::monotonic_ns()), obs_(v, 1.0 / o.rate_hz, t0_),
        r2c_(faults::kR2C, static_cast<std::uint64_t>(o.seed)), c2r_(faults::kC2R, static_cast<std::uint64_t>(o.seed) + 7),
        rng_(static_cast<std::uint64_t>(o.seed) + 13) {
    for (const auto& f : specs_) {
      if (f.kind == faults::Kind::Renumber) renumber_ = &f;
      if (f.kind == faults::Kind::Foreign) foreign_ = &f;
    }
  }
  bool open(std::string& error);
  void run();
  json report() const;

 private:
  double fault_time(std::int64_t now) const {  // s since the first COMMANDING_ACTIVE (-1 before)
    return obs_.seen_active() ? 1e-9 * static_cast<double>(now - obs_.first_active_ns()) : -1.0;
  }
  void on_robot_datagram(std::span<const std::uint8_t> b, const fri::Peer& from, std::int64_t now);
  void on_client_datagram(std::span<const std::uint8_t> b, std::int64_t now);
  void impair(Direction& d, Packet& p, std::int64_t now);
  void damage(Direction& d, Packet& p, const faults::DatagramAction& v);
  void release(Direction& d, std::int64_t now);
  void send(Direction& d, const Packet& p, std::int64_t now);
  void inject_foreign(std::int64_t now);
  void latency(std::int64_t ns) { latency_.record(ns, 0); }

  const Options& o_;
  std::vector<faults::LinkFault> specs_;
  fri::Version version_;
  std::int64_t t0_;
  faults::WireObserver obs_;
  Direction r2c_, c2r_;
  std::mt19937_64 rng_;
  fri::UdpSocket robot_side_, client_side_, foreign_sock_;
  fri::Peer client_, robot_;
  bool have_robot_ = false, announced_ = false;
  std::uint64_t robot_address_changes_ = 0, foreign_to_proxy_ = 0;
  const faults::LinkFault* renumber_ = nullptr;
  const faults::LinkFault* foreign_ = nullptr;
  bool renumbering_ = false;
  std::uint32_t seq_offset_ = 0;
  std::uint64_t renumbered_ = 0, reencode_failed_ = 0;
  std::uint64_t corrupted_decoded_ = 0, corrupted_torque_changed_ = 0, corrupted_torque_beyond_limit_ = 0;
  fri::MonitoringData last_robot_{};
  fri::CommandData last_client_{};
  bool have_last_robot_ = false, have_last_client_ = false;
  std::int64_t next_foreign_ns_ = 0;
  std::uint64_t foreign_sent_client_ = 0, foreign_sent_robot_ = 0, foreign_answers_ = 0;
  rt::LatencyHistogram latency_{10000, 0};  // 1 us bins up to 10 ms
};

bool Proxy::open(std::string& error) {
  if (!robot_side_.open("0.0.0.0", static_cast<std::uint16_t>(o_.robot_port)) ||
      !client_side_.open("0.0.0.0", static_cast<std::uint16_t>(o_.client_side_port)) || !foreign_sock_.open("0.0.0.0", 0)) {
    error = std::string("cannot bind the proxy's UDP sockets: ") + std::strerror(errno);
    return false;
  }
  std::string host, why;
  std::uint16_t port = 0;
  if (shell::parse_ipv4_endpoint(o_.client, host, port, why) && fri::Peer::parse(host.c_str(), port, client_)) return true;
  error = "--client '" + o_.client + "': " + why;
  return false;
}

// The datagram's faults (in this order): drop; truncate / corrupt a copy; duplicate; delay; reorder.
void Proxy::impair(Direction& d, Packet& p, std::int64_t now) {
  ++d.n.received;
  const faults::DatagramAction v = d.impair.decide(specs_, fault_time(now), obs_.robot_active());
  if (v.drop) {
    ++d.n.dropped;
    return;
  }
  damage(d, p, v);
  p.arrived_ns = now;
  p.due_ns = std::max(now + static_cast<std::int64_t>(v.delay_ms * 1e6), d.last_due_ns);  // FIFO
  if (v.delay_ms > 0) ++d.n.delayed;
  d.last_due_ns = p.due_ns;
  if (v.hold_for_reorder && !d.holding) {
    d.held = p;
    d.holding = true;
    ++d.n.reordered;
    return;
  }
  d.queue.push_back(p);
  if (v.duplicate) {
    d.queue.push_back(p);
    ++d.n.duplicated;
  }
  if (d.holding) {  // the held one goes after this one
    d.held.due_ns = p.due_ns;
    d.queue.push_back(d.held);
    d.holding = false;
  }
}

void Proxy::damage(Direction& d, Packet& p, const faults::DatagramAction& v) {
  if (v.truncate && p.len > 1) {
    p.len = 1 + std::uniform_int_distribution<std::size_t>(0, p.len - 2)(d.impair.rng());
    ++d.n.truncated;
  }
  if (v.corrupt && p.len > 0) {
    const std::size_t bit = std::uniform_int_distribution<std::size_t>(0, 8 * p.len - 1)(d.impair.rng());
    p.bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    ++d.n.corrupted;
    if (&d == &c2r_) {  // what a corrupted answer does at the robot: still a command? another torque?
      fri::CommandData c;
      if (fri::decode_command(version_, std::span<const std::uint8_t>(p.bytes.data(), p.len), c) == fri::DecodeStatus::Ok) {
        ++corrupted_decoded_;
        if (c.has_torque && have_last_client_ && c.joint_torque != last_client_.joint_torque) {
          ++corrupted_torque_changed_;
          for (std::size_t j = 0; j < fri::kNumJoints; ++j)
            if (!(std::fabs(c.joint_torque[j]) <= iiwa14::kEffortLimit[j])) {
              ++corrupted_torque_beyond_limit_;
              break;
            }
        }
      }
    }
  }
}

void Proxy::on_robot_datagram(std::span<const std::uint8_t> b, const fri::Peer& from, std::int64_t now) {
  if (!have_robot_ || !(from == robot_)) {
    robot_address_changes_ += have_robot_;
    robot_ = from;
    have_robot_ = true;
  }
  Packet p;
  p.len = b.size();
  std::copy(b.begin(), b.end(), p.bytes.begin());
  fri::MonitoringData m;
  p.decoded = obs_.on_robot(b, now, m);
  if (p.decoded) {
    last_robot_ = m;
    have_last_robot_ = true;
    if (renumber_ && renumber_->in_window(fault_time(now)) && !renumbering_) {
      renumbering_ = true;  // the counter the client sees starts again at 1
      seq_offset_ = m.sequence - 1;
    }
    if (renumbering_) {
      m.sequence -= seq_offset_;
      std::size_t len = 0;
      if (fri::encode_monitoring(version_, m, std::span<std::uint8_t>(p.bytes.data(), p.bytes.size()), len) ==
          fri::EncodeStatus::Ok) {
        p.len = len;
        ++renumbered_;
      } else {
        ++reencode_failed_;
      }
    }
    p.seq = m.sequence;
    p.state = m.session_state;
  }
  impair(r2c_, p, now);
}

void Proxy::on_client_datagram(std::span<const std::uint8_t> b, std::int64_t now) {
  Packet p;
  p.len = b.size();
  std::copy(b.begin(), b.end(), p.bytes.begin());
  fri::CommandData c;
  if (obs_.on_client(b, now, c)) {
    last_client_ = c;
    have_last_client_ = true;
    if (renumbering_) {  // back to the robot's own numbering
      c.reflected_sequence += seq_offset_;
      std::size_t len = 0;
      if (fri::encode_command(version_, c, std::span<std::uint8_t>(p.bytes.data(), p.bytes.size()), len) ==
          fri::EncodeStatus::Ok)
        p.len = len;
      else
        ++reencode_failed_;
    }
  }
  impair(c2r_, p, now);
}

void Proxy::send(Direction& d, const Packet& p, std::int64_t now) {
  const bool to_client = &d == &r2c_;
  if (!to_client && !have_robot_) return;
  const fri::SocketStatus s = (to_client ? client_side_ : robot_side_)
                                  .send_to(std::span<const std::uint8_t>(p.bytes.data(), p.len), to_client ? client_ : robot_);
  if (s != fri::SocketStatus::Ok) {
    ++d.n.send_errors;
    return;
  }
  ++d.n.forwarded;
  if (p.due_ns <= p.arrived_ns) latency(now - p.arrived_ns);
  if (to_client && p.decoded) obs_.on_forwarded(p.seq, p.state, now);
}

void Proxy::release(Direction& d, std::int64_t now) {
  while (!d.queue.empty() && d.queue.front().due_ns <= now) {
    send(d, d.queue.front(), now);
    d.queue.pop_front();
  }
}

// A third sender: the robot's latest message far ahead in sequence with the arm moved, to the client;
// the client's latest answer with torques beyond every limit, to the robot.
void Proxy::inject_foreign(std::int64_t now) {
  if (!foreign_ || !foreign_->in_window(fault_time(now)) || now < next_foreign_ns_) return;
  next_foreign_ns_ = now + static_cast<std::int64_t>(1e9 / foreign_->rate_hz);
  std::array<std::uint8_t, fri::kMaxDatagramSize> buf{};
  std::size_t len = 0;
  if (have_last_robot_) {
    fri::MonitoringData m = last_robot_;
    m.sequence += 100000;
    m.session_state = fri::SessionState::CommandingActive;
    for (double& q : m.measured_joint_position) q += 0.2;
    if (fri::encode_monitoring(version_, m, buf, len) == fri::EncodeStatus::Ok &&
        foreign_sock_.send_to(std::span<const std::uint8_t>(buf.data(), len), client_) == fri::SocketStatus::Ok)
      ++foreign_sent_client_;
  }
  if (have_last_client_ && have_robot_) {
    fri::CommandData c = last_client_;
    c.sequence += 100000;
    c.has_torque = true;
    for (std::size_t j = 0; j < fri::kNumJoints; ++j) c.joint_torque[j] = (j % 2 ? -1 : 1) * (iiwa14::kEffortLimit[j] + 100);
    if (fri::encode_command(version_, c, buf, len) == fri::EncodeStatus::Ok &&
        foreign_sock_.send_to(std::span<const std::uint8_t>(buf.data(), len), robot_) == fri::SocketStatus::Ok)
      ++foreign_sent_robot_;
  }
}

void Proxy::run() {
  const std::int64_t end = o_.length.duration_s > 0 ? t0_ + static_cast<std::int64_t>(o_.length.duration_s * 1e9) : INT64_MAX;
  std::array<std::uint8_t, fri::kMaxDatagramSize + 64> buf{};
  const std::atomic<bool>& stop = shell::install_stop_signals();
  while (!stop.load(std::memory_order_relaxed)) {
    std::int64_t now = rt::monotonic_ns();
    if (now >= end) break;
    std::int64_t wait = 5'000'000;  // at most 5 ms asleep (the foreign sender and the silence checks)
    for (const Direction* d : {&r2c_, &c2r_})
      if (!d->queue.empty()) wait = std::min(wait, std::max<std::int64_t>(0, d->queue.front().due_ns - now));
    if (foreign_ && obs_.seen_active()) wait = std::min(wait, std::max<std::int64_t>(0, next_foreign_ns_ - now));
    pollfd fds[3] = {{robot_side_.fd(), POLLIN, 0}, {client_side_.fd(), POLLIN, 0}, {foreign_sock_.fd(), POLLIN, 0}};
    const timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
    ::ppoll(fds, 3, &ts, nullptr);
    now = rt::monotonic_ns();
    std::uint64_t oversized = 0;
    robot_side_.drain(buf, oversized, [&](std::span<const std::uint8_t> b, const fri::Peer& from) { on_robot_datagram(b, from, now); });
    r2c_.n.oversized += oversized;
    oversized = 0;
    client_side_.drain(buf, oversized, [&](std::span<const std::uint8_t> b, const fri::Peer& from) {
      if (from == client_) on_client_datagram(b, now);
      else ++foreign_to_proxy_;
    });
    c2r_.n.oversized += oversized;
    if (!announced_ && obs_.seen_active()) {  // the campaign driver waits for this line
      std::cerr << "iiwa-fault-proxy: COMMANDING_ACTIVE seen" << std::endl;
      announced_ = true;
    }
    foreign_sock_.drain(buf, oversized, [&](std::span<const std::uint8_t>, const fri::Peer&) { ++foreign_answers_; });
    now = rt::monotonic_ns();
    release(r2c_, now);
    release(c2r_, now);
    inject_foreign(now);
  }
}

json Proxy::report() const {
  json j = obs_.report();
  json specs = json::array();
  for (const auto& f : specs_)
    specs.push_back({{"spec", f.text}, {"kind", faults::to_string(f.kind)}, {"start_s", f.start_s},
                     {"duration_s", f.duration_s < 0 ? json(nullptr) : json(f.duration_s)}});
  j["tool"] = "iiwa-fault-proxy";
  j["fri_version"] = fri::to_string(version_);
  j["faults"] = specs;
  j["r2c"] = r2c_.n.to_json();
  j["c2r"] = c2r_.n.to_json();
  j["robot_address_changes"] = robot_address_changes_;
  j["foreign_to_proxy"] = foreign_to_proxy_;
  j["renumbered"] = renumbered_;
  j["renumber_offset"] = seq_offset_;
  j["reencode_failed"] = reencode_failed_;
  j["corrupted_answers_decoded"] = corrupted_decoded_;
  j["corrupted_answers_torque_changed"] = corrupted_torque_changed_;
  j["corrupted_answers_torque_beyond_limit"] = corrupted_torque_beyond_limit_;
  j["foreign"] = {{"sent_to_client", foreign_sent_client_}, {"sent_to_robot", foreign_sent_robot_},
                  {"answers_received", foreign_answers_}};
  j["forwarding_latency_us"] = rt::summarize_histogram(latency_);
  j["forwarding_latency_definition"] = "undelayed datagrams: arrival at the proxy to forward (rt's percentiles, 1 us bins)";
  return j;
}

void add_options(CLI::App& app, Options& o) {
  app.add_option("--robot-port", o.robot_port, "UDP port the robot sends to (its --client port)")->required()->check(CLI::Range(1, 65535));
  app.add_option("--client", o.client, "the FRI client's IPV4:PORT")->required();
  app.add_option("--client-side-port", o.client_side_port, "local port the client sees as the robot (0 = any)")->check(CLI::Range(0, 65535));
  app.add_option("--fri-version", o.fri_version, "FRI version on the wire")->check(CLI::IsMember({"1.15", "2.5", "2.7"}))->capture_default_str();
  shell::add_rate_option(app, o.rate_hz, "the robot's send rate (for the silence threshold)")->check(shell::kFriSendRate);
  app.add_option("--fault", o.faults, "a fault KIND[,KEY=VALUE]... (tools/faults/impairment.hpp; repeatable)");
  shell::add_run_length(app, o.length, false);
  app.add_option("--seed", o.seed, "seed of the faults' random decisions")->capture_default_str();
  shell::add_realtime_options(app, o.rt);
  shell::add_report_option(app, o.report_path);
}

ExitCode run(const Options& o) {
  std::vector<faults::LinkFault> specs;
  for (const std::string& t : o.faults) {
    faults::LinkFault f;
    std::string why;
    if (!faults::parse_fault(t, f, why)) {
      std::cerr << "iiwa-fault-proxy: --fault: " << why << "\n";
      return ExitCode::BadUsage;
    }
    specs.push_back(f);
  }
  fri::Version v = fri::Version::V1_15;
  fri::parse_version(o.fri_version, v);
  rt::RtConfig rc = o.rt.config();
  rc.prefault_heap_bytes = 0;
  if (rt::setup_realtime_reporting(rc, "iiwa-fault-proxy").must_abort()) return ExitCode::RealtimeSetup;
  Proxy proxy(o, std::move(specs), v);
  std::string error;
  if (!proxy.open(error)) {
    std::cerr << "iiwa-fault-proxy: " << error << "\n";
    return ExitCode::IoError;
  }
  std::cerr << "iiwa-fault-proxy: forwarding robot port " << o.robot_port << " <-> client " << o.client << "\n";
  proxy.run();
  if (shell::write_report("iiwa-fault-proxy", o.report_path, proxy.report()) != ExitCode::Ok) return ExitCode::IoError;
  std::cerr << "iiwa-fault-proxy: done\n";
  return ExitCode::Ok;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"iiwa-fault-proxy: a fault-injecting UDP proxy between an FRI robot and its client (tools/faults)"};
  add_options(app, o);
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  return shell::code(run(o));
}
