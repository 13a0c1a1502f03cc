// The one CSV schema of a control cycle: a header line and one line per CycleRecord (cycle.hpp), as
// iiwa-mpc --log writes them (from its log thread) and as the simulated closed loop's per-tick log
// begins (iiwa-sim --csv adds its scoring columns after these). Columns:
//   cycle, t (robot time of the measurement, s), task_t (the task clock, s), wakeup_ns, compute_ns,
//   io_ns, slack_ns, latency_ns (measurement in -> command sent), phase_shift_ns, missed (periods
//   skipped before this cycle), fresh, commanded, fallback (the controller's), hold (the guard's damped
//   hold), limited (the guard's box or rate limit), session_state (the transport's code),
//   q1..qN, v1..vN (the measurement), tau_cmd1..tau_cmdN (the command on the wire: tau - g where the
//   robot adds gravity itself, else the whole torque), N the arm's joint count.
// format_cycle() appends one line without the newline; noexcept apart from the string's growth (the log
// thread's string keeps its capacity).
#pragma once

#include <string>

#include "loop/cycle.hpp"

namespace loop {

// The header of an N-joint arm's log (no newline).
std::string cycle_log_header(int joints);
extern const char* const kCycleLogHeader;  // of a 7-joint arm

namespace generic {
template <int N>
void format_cycle(const CycleRecord<N>& r, std::string& line);
}  // namespace generic
inline void format_cycle(const CycleRecord& r, std::string& line) { generic::format_cycle<7>(r, line); }

}  // namespace loop
