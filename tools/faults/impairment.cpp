// The fault specs of iiwa-fault-proxy and the per-datagram decisions (tools/faults/impairment.hpp).
#include "impairment.hpp"

#include <cmath>
#include <sstream>

namespace faults {

const char* to_string(Kind k) noexcept {
  switch (k) {
    case Kind::Loss: return "loss";
    case Kind::Burst: return "burst";
    case Kind::Delay: return "delay";
    case Kind::Reorder: return "reorder";
    case Kind::Duplicate: return "duplicate";
    case Kind::Corrupt: return "corrupt";
    case Kind::Truncate: return "truncate";
    case Kind::Blackhole: return "blackhole";
    case Kind::Renumber: return "renumber";
    case Kind::Foreign: return "foreign";
  }
  return "unknown";
}

namespace {

bool to_number(const std::string& s, double& v) {
  try {
    std::size_t used = 0;
    v = std::stod(s, &used);
    return used == s.size() && std::isfinite(v);
  } catch (const std::exception&) {
    return false;
  }
}

bool set_key(FaultSpec& f, const std::string& key, const std::string& value, std::string& error) {
  if (key == "dir") {
    if (value == "r2c") f.dir = kR2C;
    else if (value == "c2r") f.dir = kC2R;
    else if (value == "both") f.dir = kBoth;
    else return error = "dir must be r2c, c2r or both", false;
    return true;
  }
  double v = 0;
  if (!to_number(value, v)) return error = "'" + key + "' needs a number, not '" + value + "'", false;
  if (key == "p" && v >= 0 && v <= 1) f.p = v;
  else if (key == "k" && v >= 1 && v <= 1e6 && v == std::floor(v)) f.k = static_cast<int>(v);
  else if (key == "every" && v >= 0) f.every_s = v;
  else if (key == "ms" && v >= 0 && v <= 10'000) f.delay_ms = v;
  else if (key == "jitter" && v >= 0 && v <= 10'000) f.jitter_ms = v;
  else if (key == "rate" && v > 0 && v <= 100'000) f.rate_hz = v;
  else if (key == "start" && v >= 0) f.start_s = v;
  else if (key == "dur" && v >= 0) f.duration_s = v;
  else return error = "unknown key or value out of range: " + key + "=" + value, false;
  return true;
}

}  // namespace

bool parse_fault(const std::string& text, FaultSpec& out, std::string& error) {
  out = FaultSpec{};
  out.text = text;
  std::stringstream ss(text);
  std::string part;
  std::getline(ss, part, ',');
  bool known = false;
  for (int k = 0; k <= static_cast<int>(Kind::Foreign); ++k)
    if (part == to_string(static_cast<Kind>(k))) {
      out.kind = static_cast<Kind>(k);
      known = true;
    }
  if (!known) return error = "unknown fault '" + part + "'", false;
  while (std::getline(ss, part, ',')) {
    const auto eq = part.find('=');
    if (eq == std::string::npos) return error = "expected key=value, got '" + part + "'", false;
    if (!set_key(out, part.substr(0, eq), part.substr(eq + 1), error)) return false;
  }
  if (out.kind == Kind::Burst && out.k < 1) return error = "burst needs k=K", false;
  if (out.kind == Kind::Foreign && out.rate_hz <= 0) return error = "foreign needs rate=R", false;
  const bool needs_p = out.kind == Kind::Loss || out.kind == Kind::Reorder || out.kind == Kind::Duplicate ||
                       out.kind == Kind::Corrupt || out.kind == Kind::Truncate;
  if (needs_p && out.p <= 0) return error = std::string(to_string(out.kind)) + " needs p=P (0 < P <= 1)", false;
  return true;
}

Verdict Impairment::decide(const std::vector<FaultSpec>& faults, double t, bool active) noexcept {
  Verdict v;
  if (burst_left_.size() != faults.size()) {
    burst_left_.assign(faults.size(), 0);
    burst_started_.assign(faults.size(), -1.0);
  }
  if (t < 0) return v;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const FaultSpec& f = faults[i];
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
