// The command-line options every real-time program shares, each defined once here: the real-time set-up
// (--priority, --cpu, --rt, --dma-latency / --no-dma-latency; --threads and --worker-cpu for the programs
// that run the controller), the loop's warm-up (--warmup-cycles), the
// run length (--duration, --cycles), the rate (--rate) and the report (--report); and the parse step
// that turns a bad command line into exit code 2 with CLI11's message.
#pragma once

#include <CLI/CLI.hpp>
#include <loop/report.hpp>
#include <optional>
#include <rt/setup.hpp>
#include <string>

#include "shell/exit_code.hpp"

namespace shell {

struct RealtimeOptions {
  int priority = 80;          // SCHED_FIFO priority of the loop thread
  int cpu = -1;               // -1: no affinity
  std::string mode = "warn";  // enforce | warn | off
  bool dma_latency = true;    // hold /dev/cpu_dma_latency at 0
  long long warmup_cycles = 1000;
  int threads = 1;            // --threads: 1, or 2 (a node worker for the solver's derivative phase)
  int worker_cpu = -1;        // --worker-cpu: -1 = the highest allowed CPU other than --cpu
  bool worker_spin = false;   // --worker-spin: the worker spins between ticks instead of sleeping
  rt::RtConfig config() const;
};
// --warmup-cycles only for a program whose loop reports allocations and page faults after a warm-up.
void add_realtime_options(CLI::App& app, RealtimeOptions& o, bool with_warmup = true);

// --threads 1|2, --worker-cpu and --worker-spin, for the programs that run the controller (shell/node_worker.hpp).
void add_thread_options(CLI::App& app, RealtimeOptions& o);

// The real-time set-up of a loop program's thread (rt::setup_realtime_reporting: the warn lines or the
// enforce failure on stderr) and the start of its loop report. The caller ends with RealtimeSetup when
// report.rt.must_abort().
loop::LoopReport start_realtime(const char* program, double rate_hz, const RealtimeOptions& o);

// --duration S (default duration_s; < 0: until SIGINT/SIGTERM) or --cycles N (with_cycles).
struct RunLength {
  double duration_s = -1.0;
  long long cycles = -1;
  // The cycles to run at rate_hz; -1: until stopped.
  long long max_cycles(double rate_hz) const noexcept;
};
void add_run_length(CLI::App& app, RunLength& r, bool with_cycles = true);

// --rate HZ in [10, 4000]: the control rate, a robot's send rate, the drives' tick.
CLI::Option* add_rate_option(CLI::App& app, double& rate_hz, const std::string& what);
// The FRI send rates: a whole-millisecond send period of 1 to 100 ms (KUKA's FRI configuration).
extern const CLI::Validator kFriSendRate;

void add_report_option(CLI::App& app, std::string& path);

// Parses the command line. nullopt: go on; else the program ends with this code (Ok after --help,
// BadUsage after CLI11's message on a bad option).
std::optional<ExitCode> parse_command_line(CLI::App& app, int argc, char** argv);

}  // namespace shell
