#include "shell/options.hpp"

#include <cmath>

namespace shell {

rt::RtConfig RealtimeOptions::config() const {
  rt::RtConfig c;
  rt::parse_mode(mode, c.mode);  // checked by the option parser
  c.priority = priority;
  c.cpu = cpu;
  c.dma_latency = dma_latency;
  return c;
}

loop::LoopReport start_realtime(const char* program, double rate_hz, const RealtimeOptions& o) {
  loop::LoopReport lr;
  lr.tool = program;
  lr.rate_hz = rate_hz;
  lr.rt = rt::setup_realtime_reporting(o.config(), program);
  return lr;
}

void add_realtime_options(CLI::App& app, RealtimeOptions& o, bool with_warmup) {
  app.add_option("--priority", o.priority, "SCHED_FIFO priority of the loop thread")
      ->check(CLI::Range(1, 99))->capture_default_str();
  app.add_option("--cpu", o.cpu, "CPU to pin the loop thread to, -1 = no affinity")
      ->check(CLI::Range(-1, rt::cpu_count() - 1))->capture_default_str();
  app.add_option("--rt", o.mode, "real-time set-up: enforce (refuse to start if a step fails), warn, off")
      ->check(CLI::IsMember({"enforce", "warn", "off"}))->capture_default_str();
  app.add_flag("--dma-latency,!--no-dma-latency", o.dma_latency, "hold /dev/cpu_dma_latency at 0 (or not)")
      ->capture_default_str();
  if (with_warmup)
    app.add_option("--warmup-cycles", o.warmup_cycles, "cycles before page faults and allocations are counted")
        ->check(CLI::Range(0LL, 1000000000LL))->capture_default_str();
}

void add_thread_options(CLI::App& app, RealtimeOptions& o) {
  const CLI::Validator one_or_two(
      [](std::string& v) -> std::string {
        if (v == "1" || v == "2") return {};
        return "--threads " + v + " is not 1 or 2 (1: one thread; 2: a second pinned SCHED_FIFO thread for the node pass)";
      },
      "1|2");
  app.add_option("--threads", o.threads,
                 "1, or 2: the solver's derivative phase split with a worker thread pinned to a second CPU at --priority "
                 "(without a second allowed CPU: refused with --rt enforce, else one thread)")
      ->check(one_or_two)->capture_default_str();
  app.add_option("--worker-cpu", o.worker_cpu, "CPU of the --threads 2 worker, -1 = the highest allowed CPU other than --cpu")
      ->check(CLI::Range(-1, rt::cpu_count() - 1))->capture_default_str();
  app.add_flag("--worker-spin", o.worker_spin,
               "the --threads 2 worker spins between ticks instead of sleeping until 200 us before the next (needs "
               "sched_rt_runtime_us = -1: a SCHED_FIFO thread that never sleeps is throttled by the kernel)");
}

long long RunLength::max_cycles(double rate_hz) const noexcept {
  if (cycles > 0) return cycles;
  return duration_s > 0 ? std::llround(duration_s * rate_hz) : -1;
}

void add_run_length(CLI::App& app, RunLength& r, bool with_cycles) {
  const std::string until = r.duration_s > 0 ? "" : " (default: until SIGINT/SIGTERM)";
  CLI::Option* d = app.add_option("--duration", r.duration_s, "seconds to run" + until)->check(CLI::Range(1e-3, 1e7));
  if (r.duration_s > 0) d->capture_default_str();
  if (with_cycles) app.add_option("--cycles", r.cycles, "cycles to run (instead of --duration)")
                       ->check(CLI::Range(1LL, 1000000000LL))->excludes(d);
}

CLI::Option* add_rate_option(CLI::App& app, double& rate_hz, const std::string& what) {
  return app.add_option("--rate", rate_hz, what + ", Hz")->check(CLI::Range(10.0, 4000.0))->capture_default_str();
}

const CLI::Validator kFriSendRate(
    [](std::string& s) -> std::string {
      const double hz = std::stod(s);  // a number: the range check ran first
      const double ms = 1000.0 / hz;
      if (std::abs(ms - std::round(ms)) > 1e-9 || ms < 1.0 || ms > 100.0)
        return "FRI's send period is a whole number of ms from 1 to 100 (rate 1000, 500, 250, 200, 125, 100, ... 10 Hz)";
      return {};
    },
    "FRI RATE");

void add_report_option(CLI::App& app, std::string& path) { app.add_option("--report", path, "JSON report file"); }

std::optional<ExitCode> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? ExitCode::Ok : ExitCode::BadUsage;  // app.exit prints the help or the message
  }
  return std::nullopt;
}

}  // namespace shell
