// nlohmann-json conversion of the measurement summaries, the keys every report of the project uses
// (iiwa-rt-probe, iiwa-mpc, iiwa-robot-sim; compare_cyclictest.sh reads them). Like setup_json.hpp,
// kept out of the real-time headers: include it only where a report is written.
#pragma once

#include <nlohmann/json.hpp>

#include "rt/cycle_stats.hpp"
#include "rt/rusage.hpp"

namespace rt {

// {p50, p99, p999, p9999, max, min, avg, count, exact}, times in us.
inline void to_json(nlohmann::json& j, const LatencySummary& s) {
  j = nlohmann::json{{"p50", s.p50_us},   {"p99", s.p99_us}, {"p999", s.p999_us}, {"p9999", s.p9999_us},
                     {"max", s.max_us},   {"min", s.min_us}, {"avg", s.avg_us},   {"count", s.count},
                     {"exact", s.exact}};
}

// The loop's cycle statistics, as every report carries them: cycles, deadline_misses, overruns and
// wakeup_us / compute_us / compute_cpu_us / io_us / slack_us (summaries as above).
inline void add_cycle_stats(nlohmann::json& j, const CycleStats& stats) {
  j["cycles"] = stats.cycles();
  j["deadline_misses"] = stats.missed_periods();
  j["overruns"] = stats.overruns();
  j["wakeup_us"] = stats.summary(Metric::Wakeup);
  j["compute_us"] = stats.summary(Metric::Compute);
  j["compute_cpu_us"] = stats.summary(Metric::ComputeCpu);
  j["io_us"] = stats.summary(Metric::Io);
  j["slack_us"] = stats.summary(Metric::Slack);
}

// {page_faults: {minor, major}, context_switches: {voluntary, involuntary}}.
inline nlohmann::json rusage_json(const RusageCounters& c) {
  return {{"page_faults", {{"minor", c.minor_faults}, {"major", c.major_faults}}},
          {"context_switches", {{"voluntary", c.voluntary_switches}, {"involuntary", c.involuntary_switches}}}};
}

}  // namespace rt
