// The link faults of iiwa-fault-proxy: what one fault does to the datagrams of one direction in its time
// window. A fault is given in the project's fault grammar (shell/fault_spec.hpp), KIND[,KEY=VALUE]...:
//   loss,p=P              drop each datagram with probability P
//   burst,k=K[,every=S]   drop K consecutive datagrams at the window's start (again every S s), each burst
//                         starting at the first datagram in COMMANDING_ACTIVE at or after its time
//   delay,ms=D[,jitter=J] hold each datagram D ms plus a uniform [0, J] ms (order kept: FIFO)
//   reorder,p=P           with probability P a datagram is held back and sent after the next one
//   duplicate,p=P         send a datagram twice
//   corrupt,p=P           flip one random bit (after the UDP checksum: what a faulty link or middlebox does)
//   truncate,p=P          cut a datagram to a random length 1 .. n-1
//   blackhole             drop everything (a peer gone from the other's view)
//   renumber              the robot's sequence counter starts again at 1 (robot -> controller, re-encoded;
//                         the reflected sequence of the controller's answers is mapped back so the robot
//                         still accepts them: a counter restart without a silence)
//   foreign,rate=R        a third sender: valid FRI datagrams from another socket, R per s, to the
//                         controller (a copy of the robot's latest message, COMMANDING_ACTIVE, far ahead
//                         in sequence, positions moved) and to the robot (a copy of the controller's latest
//                         answer with torques beyond every limit)
// Common keys: dir=r2c|c2r|both (default both; renumber and foreign ignore it), start=S (s after the
// proxy first saw COMMANDING_ACTIVE; default 0), dur=S (default: to the end).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace faults {

enum class Kind : std::uint8_t { Loss, Burst, Delay, Reorder, Duplicate, Corrupt, Truncate, Blackhole, Renumber, Foreign };
const char* to_string(Kind k) noexcept;

enum Direction : std::uint8_t { kR2C = 1, kC2R = 2, kBoth = 3 };

struct LinkFault {
  Kind kind = Kind::Loss;
  std::uint8_t dir = kBoth;
  double p = 0.0;        // loss, reorder, duplicate, corrupt, truncate
  int k = 0;             // burst length
  double every_s = 0.0;  // burst repeat period (0: once)
  double delay_ms = 0.0, jitter_ms = 0.0;
  double rate_hz = 0.0;  // foreign
  double start_s = 0.0, duration_s = -1.0;  // window after the first COMMANDING_ACTIVE; < 0: to the end
  std::string text;
  bool in_window(double t) const noexcept { return t >= start_s && (duration_s < 0 || t < start_s + duration_s); }
};

// false + why (naming the key) on a bad spec; a key the kind does not take is refused.
bool parse_fault(const std::string& text, LinkFault& out, std::string& error);

// What to do with one datagram.
struct DatagramAction {
  bool drop = false;
  bool duplicate = false;
  bool hold_for_reorder = false;
  bool corrupt = false;
  bool truncate = false;
  double delay_ms = 0.0;
};

// The random decisions of every fault for one direction (one per proxy direction).
class Impairment {
 public:
  Impairment(std::uint8_t dir, std::uint64_t seed) : dir_(dir), rng_(seed) {}
  // t: s since the first COMMANDING_ACTIVE (< 0 before it: no fault acts); active: the robot's session is
  // in COMMANDING_ACTIVE now (a burst due while it is not waits for it, so that it hits a commanding
  // session whatever this machine's stalls did to the session before).
  DatagramAction decide(const std::vector<LinkFault>& faults, double t, bool active = true) noexcept;
  std::mt19937_64& rng() noexcept { return rng_; }

 private:
  bool chance(double p) noexcept { return p > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  std::uint8_t dir_;
  std::mt19937_64 rng_;
  std::vector<double> burst_started_;  // per fault: window time of the current burst's start (-1: none)
  std::vector<int> burst_left_;
};

}  // namespace faults
