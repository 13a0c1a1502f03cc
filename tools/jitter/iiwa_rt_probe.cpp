// iiwa-rt-probe: runs the rt/ periodic loop exactly as the controller will (full real-time
// set-up, absolute deadlines, skip policy, per-cycle measurement, optional CSV log through the
// SPSC ring), with a synthetic busy-wait "compute" load instead of the MPC, and writes a JSON
// report plus, optionally, the wake-up latency histogram in cyclictest's -h format. It is the
// default loop of compare_cyclictest.sh; the controller binary emits the same JSON keys.
//
// Exit codes: 0 ok, 2 bad options, 3 real-time set-up failed in enforce mode, 4 output error.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "rt/clock.hpp"
#include "rt/cycle_stats.hpp"
#include "rt/cyclictest_format.hpp"
#include "rt/log_writer.hpp"
#include "rt/periodic.hpp"
#include "rt/report_json.hpp"
#include "rt/rusage.hpp"
#include "rt/setup.hpp"
#include "rt/setup_json.hpp"
#include "rt/spsc_ring.hpp"
#include "shell/options.hpp"
#include "shell/report_file.hpp"

namespace {

using nlohmann::json;

struct Options {
  std::int64_t period_us = 1000;
  std::int64_t cycles = 10000;
  shell::RealtimeOptions rt;
  std::int64_t busy_us = 0;
  bool no_mlock = false;
  std::size_t prefault_stack_kib = 256;
  std::size_t prefault_heap_mib = 8;
  std::size_t hist_bins = 10000;
  std::int64_t outlier_threshold_us = 0;
  std::int64_t samples = -1;
  std::string json_path = "-";
  std::string histogram_path;
  std::string csv_path;
  int log_cpu = -1;
};

// The synthetic compute load: spin on the clock (keeps the CPU busy like a solver would).
void busy_wait_ns(std::int64_t ns) noexcept {
  const std::int64_t end = rt::monotonic_ns() + ns;
  while (rt::monotonic_ns() < end) {
  }
}

void format_csv(const rt::CycleSample& s, std::string& line) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%llu,%lld,%lld,%lld,%lld,%lld,%llu", static_cast<unsigned long long>(s.cycle),
                static_cast<long long>(s.wakeup_ns), static_cast<long long>(s.compute_ns),
                static_cast<long long>(s.compute_cpu_ns), static_cast<long long>(s.io_ns),
                static_cast<long long>(s.slack_ns), static_cast<unsigned long long>(s.missed));
  line += buf;
}

rt::RtConfig rt_config(const Options& o) {
  rt::RtConfig cfg = o.rt.config();
  cfg.lock_memory = !o.no_mlock;
  cfg.prefault_stack_bytes = o.prefault_stack_kib * 1024;
  cfg.prefault_heap_bytes = o.prefault_heap_mib << 20;
  return cfg;
}

rt::CycleStatsConfig stats_config(const Options& o) {
  rt::CycleStatsConfig sc;
  sc.sample_capacity = static_cast<std::size_t>(o.samples >= 0 ? o.samples : std::min<std::int64_t>(o.cycles, 200000));
  sc.histogram_bins = o.hist_bins;
  if (o.outlier_threshold_us > 0) sc.outlier_threshold_ns = o.outlier_threshold_us * rt::kNsPerUs;
  return sc;
}

// The JSON report of a finished run (the log's counts only when there was a log).
json report_json(const Options& o, const rt::CycleStats& stats, const rt::RusageDelta& usage,
                 const rt::RtSetupReport& report, const json& log) {
  json j;
  j["tool"] = "iiwa-rt-probe";
  j["period_us"] = o.period_us;
  j["priority"] = o.rt.priority;
  j["cpu"] = o.rt.cpu;
  j["busy_us"] = o.busy_us;
  rt::add_cycle_stats(j, stats);
  const rt::LatencyHistogram& h = stats.histogram(rt::Metric::Wakeup);
  j["histogram"] = {{"bins", h.bin_count()},
                    {"overflows", h.overflows()},
                    {"outlier_cycles", std::vector<std::uint64_t>(h.outliers().begin(), h.outliers().end())},
                    {"outliers_not_listed", h.outliers_dropped()},
                    {"file", o.histogram_path.empty() ? json(nullptr) : json(o.histogram_path)}};
  const json thread_usage = rt::rusage_json(usage.thread());
  j["page_faults"] = thread_usage["page_faults"];
  j["context_switches"] = thread_usage["context_switches"];
  j["process"] = rt::rusage_json(usage.process());
  if (!log.is_null()) j["log"] = log;
  j["rt"] = report;
  return j;
}

shell::ExitCode run(const Options& o) {
  const rt::RtConfig cfg = rt_config(o);

  // Everything the loop touches is allocated before the set-up (mlockall then locks it).
  rt::CycleStats stats(stats_config(o));
  rt::SpscRing<rt::CycleSample> ring(1 << 14);
  rt::LogWriterOptions lo;
  lo.cpu = o.log_cpu;
  rt::LogWriter<rt::CycleSample> log(ring, o.csv_path, "cycle,wakeup_ns,compute_ns,compute_cpu_ns,io_ns,slack_ns,missed",
                                     format_csv, lo);
  std::string error;
  if (!o.csv_path.empty() && !log.start(error)) {
    std::cerr << "iiwa-rt-probe: " << error << "\n";
    return shell::ExitCode::IoError;
  }

  const rt::RtSetupReport report = rt::setup_realtime_reporting(cfg, "iiwa-rt-probe");
  if (report.must_abort()) {
    log.stop();
    return shell::ExitCode::RealtimeSetup;
  }

  // ---- the loop: no printing, locking or allocation from here to the end of the loop ----
  const bool logging = !o.csv_path.empty();
  const std::int64_t busy_ns = o.busy_us * rt::kNsPerUs;
  rt::PeriodicTimer<> timer(o.period_us * rt::kNsPerUs);
  rt::CycleMeter meter;
  rt::RusageDelta usage;
  usage.begin();
  timer.start();
  for (std::int64_t i = 0; i < o.cycles; ++i) {
    const rt::WakeResult w = timer.wait_next();
    meter.begin(w);
    meter.compute_begin();
    if (busy_ns > 0) busy_wait_ns(busy_ns);
    meter.compute_end();
    rt::CycleSample s = meter.end();
    s.cycle = stats.cycles();
    stats.record(s);
    if (logging) ring.push(s);
  }
  usage.end();
  // ---- end of the loop ----
  log.stop();

  const json log_counts =
      logging ? json{{"file", o.csv_path}, {"written", log.written()}, {"dropped", ring.drops()}} : json(nullptr);
  const json j = report_json(o, stats, usage, report, log_counts);

  if (!o.histogram_path.empty() &&
      !rt::write_cyclictest_file(o.histogram_path, rt::to_cyclictest(stats.histogram(rt::Metric::Wakeup)), error)) {
    std::cerr << "iiwa-rt-probe: " << error << "\n";
    return shell::ExitCode::IoError;
  }
  return shell::write_report("iiwa-rt-probe", o.json_path, j);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const int last_cpu = rt::cpu_count() - 1;
  CLI::App app{"iiwa-rt-probe: the rt/ periodic loop with a synthetic load; JSON jitter report"};
  app.add_option("--period-us", o.period_us, "loop period in us")->check(CLI::Range(std::int64_t{50}, std::int64_t{1000000}));
  app.add_option("--cycles", o.cycles, "number of cycles")->check(CLI::Range(std::int64_t{1}, std::int64_t{100000000}));
  shell::add_realtime_options(app, o.rt, false);
  app.add_option("--busy-us", o.busy_us, "synthetic compute load per cycle (busy wait), us")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1000000}));
  app.add_flag("--no-mlock", o.no_mlock, "skip mlockall and the malloc settings");
  app.add_option("--prefault-stack-kib", o.prefault_stack_kib, "stack to prefault, KiB")
      ->check(CLI::Range(std::size_t{0}, std::size_t{4096}));
  app.add_option("--prefault-heap-mib", o.prefault_heap_mib, "heap to prefault, MiB")
      ->check(CLI::Range(std::size_t{0}, std::size_t{4096}));
  app.add_option("--hist-bins", o.hist_bins, "histogram bins (1 us each)")->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  app.add_option("--outlier-threshold-us", o.outlier_threshold_us, "also list cycles with latency >= this (0 = overflows only)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1000000}));
  app.add_option("--samples", o.samples, "per-cycle samples kept for exact percentiles (default min(cycles, 200000))")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{10000000}));
  app.add_option("--json", o.json_path, "JSON report file ('-' = stdout)");
  app.add_option("--histogram", o.histogram_path, "write the wake-up latency histogram here (cyclictest -h format)");
  app.add_option("--csv", o.csv_path, "per-cycle CSV log (written by the non-real-time log thread)");
  app.add_option("--log-cpu", o.log_cpu, "CPU for the log thread, -1 = any")->check(CLI::Range(-1, last_cpu));
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  if (o.busy_us >= o.period_us)
    std::cerr << "iiwa-rt-probe: note: --busy-us " << o.busy_us << " >= --period-us " << o.period_us
              << ": every cycle will overrun\n";
  return shell::code(run(o));
}
