// The fault specs of iiwa-fault-proxy and the per-datagram decisions (tools/faults/impairment.hpp).
#include "impairment.hpp"

#include <cmath>
#include <shell/fault_spec.hpp>

namespace faults {

namespace {
constexpr const char* kKindNames[] = {"loss",    "burst",    "delay",     "reorder",  "duplicate",
                                      "corrupt", "truncate", "blackhole", "renumber", "foreign"};
static_assert(std::size(kKindNames) == static_cast<std::size_t>(Kind::Foreign) + 1);
}  // namespace

const char* to_string(Kind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < std::size(kKindNames) ? kKindNames[i] : "unknown";
}

namespace {

// The keys of one kind (the common dir, start and dur first).
bool read_keys(shell::FaultSpec& s, LinkFault& f, std::string& error) {
  std::string dir;
  if (!s.choice("dir", {"r2c", "c2r", "both"}, "both", dir, error) || !s.number("start", 0.0, 1e7, 0.0, f.start_s, error) ||
      !s.number("dur", 0.0, 1e7, -1.0, f.duration_s, error))
    return false;
  f.dir = dir == "r2c" ? kR2C : dir == "c2r" ? kC2R : kBoth;
  switch (f.kind) {
    case Kind::Loss: case Kind::Reorder: case Kind::Duplicate: case Kind::Corrupt: case Kind::Truncate:
      return s.required_number("p", 1e-9, 1.0, f.p, error);
    case Kind::Burst: {
      long long k = 0;
      if (!s.required_integer("k", 1, 1'000'000, k, error)) return false;
      f.k = static_cast<int>(k);
      return s.number("every", 0.0, 1e7, 0.0, f.every_s, error);
    }
    case Kind::Delay:
      return s.required_number("ms", 0.0, 10'000.0, f.delay_ms, error) && s.number("jitter", 0.0, 10'000.0, 0.0, f.jitter_ms, error);
    case Kind::Foreign: return s.required_number("rate", 1e-9, 100'000.0, f.rate_hz, error);
    case Kind::Blackhole: case Kind::Renumber: return true;
  }
  return true;
}

}  // namespace

bool parse_fault(const std::string& text, LinkFault& out, std::string& error) {
  shell::FaultSpec s;
  int kind = 0;
  if (!shell::FaultSpec::parse(text, kKindNames, s, kind, error)) return false;
  out = LinkFault{};
  out.kind = static_cast<Kind>(kind);
  out.text = text;
  return read_keys(s, out, error) && s.finish(error);
}

DatagramAction Impairment::decide(const std::vector<LinkFault>& faults, double t, bool active) noexcept {
  DatagramAction v;
  if (burst_left_.size() != faults.size()) {
    burst_left_.assign(faults.size(), 0);
    burst_started_.assign(faults.size(), -1.0);
  }
  if (t < 0) return v;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const LinkFault& f = faults[i];
    if (!(f.dir & dir_) || !f.in_window(t)) continue;
    switch (f.kind) {
      case Kind::Loss: v.drop |= chance(f.p); break;
      case Kind::Blackhole: v.drop = true; break;
      case Kind::Burst: {
        const double since = t - f.start_s;
        const double slot = f.every_s > 0 ? f.start_s + f.every_s * std::floor(since / f.every_s) : f.start_s;
        if (slot != burst_started_[i] && active) {  // a new burst begins (in a commanding session)
          burst_started_[i] = slot;
          burst_left_[i] = f.k;
        }
        if (burst_left_[i] > 0) {
          --burst_left_[i];
          v.drop = true;
        }
        break;
      }
      case Kind::Delay:
        v.delay_ms += f.delay_ms + (f.jitter_ms > 0 ? std::uniform_real_distribution<double>(0, f.jitter_ms)(rng_) : 0.0);
        break;
      case Kind::Reorder: v.hold_for_reorder |= chance(f.p); break;
      case Kind::Duplicate: v.duplicate |= chance(f.p); break;
      case Kind::Corrupt: v.corrupt |= chance(f.p); break;
      case Kind::Truncate: v.truncate |= chance(f.p); break;
      case Kind::Renumber:
      case Kind::Foreign: break;  // not per datagram (the proxy does them)
    }
  }
  return v;
}

}  // namespace faults
