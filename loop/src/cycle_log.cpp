#include "loop/cycle_log.hpp"

#include <cstdio>

namespace loop {

const char* const kCycleLogHeader =
    "cycle,t,task_t,wakeup_ns,compute_ns,io_ns,slack_ns,latency_ns,phase_shift_ns,missed,fresh,commanded,fallback,hold,"
    "limited,session_state,q1,q2,q3,q4,q5,q6,q7,v1,v2,v3,v4,v5,v6,v7,tau_cmd1,tau_cmd2,tau_cmd3,tau_cmd4,tau_cmd5,"
    "tau_cmd6,tau_cmd7";

std::string cycle_log_header(int joints) {
  std::string h =
      "cycle,t,task_t,wakeup_ns,compute_ns,io_ns,slack_ns,latency_ns,phase_shift_ns,missed,fresh,commanded,fallback,"
      "hold,limited,session_state";
  for (const char* name : {"q", "v", "tau_cmd"})
    for (int j = 1; j <= joints; ++j) {
      h += ',';
      h += name;
      h += std::to_string(j);
    }
  return h;
}

namespace generic {

template <int N>
void format_cycle(const CycleRecord<N>& r, std::string& line) {
  char buf[256];
  const rt::CycleSample& s = r.sample;
  std::snprintf(buf, sizeof buf, "%llu,%.6f,%.6f,%lld,%lld,%lld,%lld,%lld,%lld,%llu,%d,%d,%d,%d,%d,%u",
                static_cast<unsigned long long>(r.cycle), r.t, r.task_t, static_cast<long long>(s.wakeup_ns),
                static_cast<long long>(s.compute_ns), static_cast<long long>(s.io_ns), static_cast<long long>(s.slack_ns),
                static_cast<long long>(r.latency_ns), static_cast<long long>(r.phase_shift_ns),
                static_cast<unsigned long long>(s.missed), r.rx == RxStatus::Fresh, r.commanded,
                r.rx == RxStatus::Fresh && r.tick == control::TickStatus::Fallback, r.hold, r.limited, r.state);
  line += buf;
  for (const double* a : {r.q, r.v, r.tau_sent})
    for (int j = 0; j < N; ++j) {
      std::snprintf(buf, sizeof buf, ",%.7g", a[j]);
      line += buf;
    }
}

#define LOOP_CYCLE_LOG(n) template void format_cycle<n>(const CycleRecord<n>&, std::string&);
SOLVER_JOINT_COUNTS(LOOP_CYCLE_LOG)
#undef LOOP_CYCLE_LOG

}  // namespace generic

}  // namespace loop
