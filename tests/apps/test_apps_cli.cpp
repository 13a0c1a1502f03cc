// iiwa-mpc, iiwa-mpc-bringup and iiwa-robot-sim as programs, without a session: the static binaries,
// what the deployable one does not carry, --help, option and config errors (exit 2, a message naming the
// option/key, quickly, nothing started), and the enforce-mode real-time set-up failure that only the
// running process can detect (exit 3).
#include <elf.h>
#include <sched.h>
#include <linux/capability.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "common.hpp"

namespace apps_test {
namespace {

// ------------------------------------------------------------------------------------------------
// The deployable binary is fully static: no program interpreter (PT_INTERP) and no dynamic section
// (so no DT_NEEDED), read from the ELF itself; `file` agrees when it is installed.
struct ElfLinkage {
  bool ok = false, has_interp = false, has_dynamic = false;
  std::string error;
};
ElfLinkage read_elf(const std::string& path) {
  ElfLinkage r;
  std::ifstream f(path, std::ios::binary);
  Elf64_Ehdr eh{};
  if (!f.read(reinterpret_cast<char*>(&eh), sizeof eh)) return r.error = "cannot read the ELF header", r;
  if (std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0 || eh.e_ident[EI_CLASS] != ELFCLASS64)
    return r.error = "not a 64-bit ELF file", r;
  for (int i = 0; i < eh.e_phnum; ++i) {
    Elf64_Phdr ph{};
    f.seekg(static_cast<std::streamoff>(eh.e_phoff + static_cast<std::uint64_t>(i) * eh.e_phentsize));
    if (!f.read(reinterpret_cast<char*>(&ph), sizeof ph)) return r.error = "truncated program headers", r;
    if (ph.p_type == PT_INTERP) r.has_interp = true;
    if (ph.p_type == PT_DYNAMIC) r.has_dynamic = true;
  }
  r.ok = true;
  return r;
}

TEST(AppsCli, MpcIsStaticallyLinked) {
#if !IIWA_STATIC_APPS
  GTEST_SKIP() << "sanitizer build (IIWA_SANITIZE): the sanitizer runtimes cannot be linked statically, so the "
                  "programs link dynamically here; the deployable build checks the static link";
#endif
  for (const std::string& exe : {kMpc, kBringup, kRobot}) {
    const ElfLinkage e = read_elf(exe);
    ASSERT_TRUE(e.ok) << exe << ": " << e.error;
    EXPECT_FALSE(e.has_interp) << exe << " has a PT_INTERP (dynamic loader)";
    EXPECT_FALSE(e.has_dynamic) << exe << " has a dynamic section (DT_NEEDED libraries)";
  }
  const fs::path d = test_dir();
  const auto f = run_program({"file", "-L", kMpc}, d, "file", 20s);
  if (f.exit.exited && f.exit.exit_code == 0) {
    EXPECT_NE(f.out.find("statically linked"), std::string::npos) << f.out;
  } else {
    std::printf("`file` not available (%s): checked the ELF headers only\n", f.exit.describe().c_str());
  }
}

// The deployable binary carries no bring-up or test hook (those are iiwa-mpc-bringup's): its link line
// names no simulator, fault-injection or task-metrics library, none of their code is in it (its symbol
// table, with the bring-up binary as the positive control), and it refuses their options.
TEST(AppsCli, DeployableMpcHasNoBringUpCode) {
  std::ifstream link(IIWA_MPC_LINK_FILE);
  ASSERT_TRUE(link) << IIWA_MPC_LINK_FILE;
  const std::string line((std::istreambuf_iterator<char>(link)), std::istreambuf_iterator<char>());
  ASSERT_NE(line.find("libiiwa_controller_program.a"), std::string::npos) << "not iiwa-mpc's link line: " << line;
  for (const char* lib : {"libiiwa_sim.a", "libiiwa_sim_task.a", "libiiwa_sim_drives.a", "libiiwa_loop_sim.a",
                          "libiiwa_closed_loop.a", "fault", "metrics", "bringup"})
    EXPECT_EQ(line.find(lib), std::string::npos) << "iiwa-mpc links " << lib << ": " << line;
  const fs::path d = test_dir();
  auto symbols = [&](const std::string& exe, const char* name) {
    const auto r = run_program({"nm", "-C", exe}, d, name, 60s);
    EXPECT_TRUE(r.exit.exited && r.exit.exit_code == 0) << "nm " << exe << ": " << r.exit.describe() << r.err;
    return r.out;
  };
  const std::string deployed = symbols(kMpc, "nm_mpc"), bringup = symbols(kBringup, "nm_bringup");
  for (const char* code : {"sim::generic::RobotSim<7>::", "loop::generic::SimTransport<7>::", "bringup::generic::FaultInjecting",
                           "shell::generic::read_program_task<7>"}) {
    EXPECT_NE(bringup.find(code), std::string::npos) << "positive control: iiwa-mpc-bringup has no " << code;
    EXPECT_EQ(deployed.find(code), std::string::npos) << "iiwa-mpc contains " << code;
  }
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--transport", "sim"},
                                              std::vector<std::string>{"--inject-fault", "nan,start=1"},
                                              std::vector<std::string>{"--pace", "none"}}) {
    std::vector<std::string> argv{kMpc};
    argv.insert(argv.end(), bad.begin(), bad.end());
    const auto r = run_program(argv, d, "refused", 20s);
    EXPECT_EQ(r.exit.exit_code, 2) << bad[0] << " " << bad[1] << ": " << r.err;
    EXPECT_NE(r.err.find(bad[0]), std::string::npos) << r.err;
  }
}

// `opt` appears as a whole option name (not as the prefix of a longer one).
bool lists_option(const std::string& text, const std::string& opt) {
  for (auto p = text.find(opt); p != std::string::npos; p = text.find(opt, p + 1)) {
    const char next = p + opt.size() < text.size() ? text[p + opt.size()] : ' ';
    if (!(std::isalnum(static_cast<unsigned char>(next)) || next == '-' || next == '_')) return true;
  }
  return false;
}

TEST(AppsCli, HelpListsEveryOption) {
  const fs::path d = test_dir();
  const auto r = run_program({kMpc, "--help"}, d, "help", 20s);
  ASSERT_TRUE(r.exit.exited) << r.exit.describe();
  EXPECT_EQ(r.exit.exit_code, 0);
  const std::string text = r.out + r.err;
  for (const char* opt : {"--transport", "--port", "--bind", "--controller", "--config", "--set", "--rate", "--horizon",
                          "--iterations", "--iteration-cutoff-us", "--priority", "--cpu", "--cycles", "--duration", "--rt",
                          "--no-dma-latency", "--report", "--log", "--histogram", "--connect-timeout", "--lost-timeout",
                          "--warmup-cycles", "--velocity-cutoff-hz", "--log-cpu", "--threads", "--worker-cpu", "--can-if", "--can-log",
                          "--can-heartbeat-ms", "--can-heartbeat-timeout-ms", "--can-watchdog-cycles",
                          "--can-feedback-timeout", "--can-rx-window", "--can-quick-stop-damping"})
    EXPECT_TRUE(lists_option(text, opt)) << "--help does not list " << opt << "\n" << text;
  EXPECT_NE(text.find("{fri,can}"), std::string::npos);
  EXPECT_NE(text.find("{enforce,warn,off}"), std::string::npos);

  const auto rr = run_program({kRobot, "--help"}, d, "robot-help", 20s);
  ASSERT_TRUE(rr.exit.exited) << rr.exit.describe();
  EXPECT_EQ(rr.exit.exit_code, 0);
  for (const char* opt : {"--client", "--bind-port", "--duration", "--cycles", "--rt", "--timeout-cycles", "--push",
                          "--report", "--priority", "--cpu", "--rate"})
    EXPECT_TRUE(lists_option(rr.out + rr.err, opt)) << "robot --help lacks " << opt;
}

// ------------------------------------------------------------------------------------------------
// Bad options: exit 2 with a message naming the option, quickly (no start-up work), and nothing
// started: no report written, the port not bound.
struct BadCase {
  std::string exe;
  std::vector<std::string> args;
  std::string names;  // the message must contain this
};

void expect_rejected(const BadCase& c, const fs::path& d, int i) {
  const fs::path report = d / ("report-" + std::to_string(i) + ".json");
  std::vector<std::string> argv{c.exe};
  argv.insert(argv.end(), c.args.begin(), c.args.end());
  argv.insert(argv.end(), {"--report", report.string()});
  std::string line;
  for (const auto& a : argv) line += a + " ";
  const auto r = run_program(argv, d, "bad-" + std::to_string(i), 20s);
  ASSERT_TRUE(r.exit.exited) << line << ": " << r.exit.describe();
  EXPECT_EQ(r.exit.exit_code, 2) << line << "\n" << r.err;
  EXPECT_NE((r.err + r.out).find(c.names), std::string::npos) << line << ": the message does not name '" << c.names
                                                               << "':\n" << r.err << r.out;
  EXPECT_LT(r.exit.elapsed.count(), 2.0) << line << " took " << r.exit.elapsed.count() << " s";
  EXPECT_FALSE(fs::exists(report)) << line << " wrote a report";
}

TEST(AppsCli, OutOfRangeOptionsExit2NamingTheOption) {
  const fs::path d = test_dir();
  const std::string port = std::to_string(test_port(kPortOptions));
  const std::vector<BadCase> cases{
      {kMpc, {"--port", "0"}, "--port"},
      {kMpc, {"--port", "65536"}, "--port"},
      {kMpc, {"--rate", "5"}, "--rate"},
      {kMpc, {"--priority", "100"}, "--priority"},
      {kMpc, {"--priority", "0"}, "--priority"},
      {kMpc, {"--horizon", "0"}, "--horizon"},
      {kMpc, {"--iterations", "0"}, "--iterations"},
      {kMpc, {"--transport", "ethercat"}, "--transport"},
      {kMpc, {"--rt", "maybe"}, "--rt"},
      {kMpc, {"--controller", "pid"}, "--controller"},
      {kMpc, {"--rt", "enforce", "--cpu", "999"}, "--cpu"},
      {kMpc, {"--lost-timeout", "0"}, "--lost-timeout"},
      {kMpc, {"--cycles", "0"}, "--cycles"},
      {kMpc, {"--cycles", "10", "--duration", "1"}, "--duration"},
      {kMpc, {"--port", port, "--bogus-option"}, "--bogus-option"},
      {kMpc, {"--config", "/nonexistent/task.yaml"}, "--config"},
      {kBringup, {"--transport", "sim", "--cycles", "5", "--set", "ocp.no_such_key=1"}, "ocp.no_such_key"},
      {kRobot, {"--client", "nonsense"}, "--client"},
      {kRobot, {"--client", "127.0.0.1:99999"}, "--client"},
      {kRobot, {"--client", "127.0.0.1:0"}, "--client"},
      {kRobot, {"--client", "localhost:" + port}, "--client"},  // dotted quad only, no name lookup
      {kRobot, {"--duration", "1"}, "--client"},                // required
      {kRobot, {"--client", "127.0.0.1:" + port, "--rate", "333"}, "--rate"},
      {kRobot, {"--client", "127.0.0.1:" + port, "--timeout-cycles", "0"}, "--timeout-cycles"},
      {kRobot, {"--client", "127.0.0.1:" + port, "--push", "1,2,3"}, "--push"},
      {kRobot, {"--client", "127.0.0.1:" + port, "--push", "-1,0.1,0,0,10"}, "--push"},
      {kRobot, {"--client", "127.0.0.1:" + port, "--priority", "100"}, "--priority"},
      {kRobot, {"--client", "127.0.0.1:" + port, "--plant", "franka"}, "--plant"},
      {kRobot, {"--client", "127.0.0.1:" + port, "--set", "plant.torque_noise=-1"}, "plant.torque_noise"},
      {kDriveSim, {"--can-if", "vcan0", "--plant", "franka"}, "--plant"},
      {kDriveSim, {"--can-if", "vcan0", "--set", "plant.delay_ticks=99"}, "plant.delay_ticks"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) expect_rejected(cases[i], d, static_cast<int>(i));
}

// The FRI robot simulator runs the plant it is given (no client answers: it monitors for the duration) and
// its report names the preset and the seed.
TEST(AppsCli, RobotSimRunsThePlantItIsGiven) {
  const fs::path d = test_dir();
  const std::string port = std::to_string(test_port(kPortOptions));
  const fs::path report = d / "robot_plant.json";
  const auto r = run_program({kRobot, "--client", "127.0.0.1:" + port, "--duration", "0.2", "--rt", "off", "--plant", "iiwa",
                              "--seed", "3", "--report", report.string()},
                             d, "robot_plant", 20s);
  ASSERT_TRUE(r.exit.exited && r.exit.exit_code == 0) << r.exit.describe() << "\n" << r.err;
  std::ifstream f(report);
  std::stringstream text;
  text << f.rdbuf();
  EXPECT_NE(text.str().find("\"preset\": \"iiwa\""), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"seed\": 3"), std::string::npos) << text.str();
}

// A task file with a required key missing: exit 2 naming the key (both programs read the file).
TEST(AppsCli, ConfigWithMissingKeyExit2NamingTheKey) {
  const fs::path d = test_dir();
  std::ifstream in(IIWA_TASK_FILE);
  ASSERT_TRUE(in) << IIWA_TASK_FILE;
  std::ofstream out(d / "task.yaml");
  std::string line;
  int removed = 0;
  while (std::getline(in, line)) {
    if (line.rfind("  node_dt:", 0) == 0) {
      ++removed;
      continue;
    }
    out << line << "\n";
  }
  out.close();
  ASSERT_EQ(removed, 1) << "the task file has no ocp.node_dt line to remove";
  const std::string cfg = (d / "task.yaml").string();
  expect_rejected({kBringup, {"--transport", "sim", "--cycles", "10", "--config", cfg}, "ocp.node_dt"}, d, 0);
  expect_rejected({kMpc, {"--transport", "fri", "--port", std::to_string(test_port(kPortConfig)), "--config", cfg},
                   "ocp.node_dt"},
                  d, 1);
  // The unmodified file is accepted (the failure above is the missing key, nothing else).
  const auto ok = run_program({kBringup, "--max-deadline-miss-ratio", "1", "--transport", "sim", "--cycles", "10", "--rt", "off", "--config", IIWA_TASK_FILE},
                              d, "good", 30s);
  EXPECT_TRUE(ok.exit.exited && ok.exit.exit_code == 0) << ok.exit.describe() << "\n" << ok.err;
}

// (The short --transport sim runs in this file check options, configs and the set-up, not timing:
// --max-deadline-miss-ratio 1 keeps a skipped period on this VM from making the run degraded, exit 5.)

// The header of robot/tasks/pick_place.yaml says the sim section is optional: a file without it runs.
TEST(AppsCli, ConfigWithoutOptionalSimSectionIsAccepted) {
  const fs::path d = test_dir();
  std::ifstream in(IIWA_TASK_FILE);
  std::ofstream out(d / "task.yaml");
  std::string line;
  bool in_sim = false;
  while (std::getline(in, line)) {
    if (line.rfind("sim:", 0) == 0) in_sim = true;
    else if (!line.empty() && line[0] != ' ' && line[0] != '#') in_sim = false;
    if (!in_sim) out << line << "\n";
  }
  out.close();
  const auto r = run_program({kBringup, "--max-deadline-miss-ratio", "1", "--transport", "sim", "--cycles", "10", "--rt", "off", "--config",
                              (d / "task.yaml").string()},
                             d, "nosim", 30s);
  EXPECT_TRUE(r.exit.exited && r.exit.exit_code == 0) << r.exit.describe() << "\n" << r.err;
}

// ------------------------------------------------------------------------------------------------
// --rt enforce: a set-up step that fails at run time (not detectable by the option parser) stops
// the program with exit 3 and a message naming the step, before the loop (no report). The child
// loses SCHED_FIFO: RLIMIT_RTPRIO 0 and, for root, CAP_SYS_NICE dropped from its bounding set (an
// exec'ed root process gets the bounding set as its capabilities).
bool drop_realtime_permission() {
  const rlimit zero{0, 0};
  if (::setrlimit(RLIMIT_RTPRIO, &zero) != 0) return false;
  if (::geteuid() == 0) {
    if (::prctl(PR_CAPBSET_DROP, CAP_SYS_NICE, 0, 0, 0) != 0) return false;
    ::prctl(PR_CAP_AMBIENT, PR_CAP_AMBIENT_CLEAR_ALL, 0, 0, 0);
  }
  return true;
}

TEST(AppsCli, EnforceSetupFailureExit3NamingTheStep) {
  const fs::path d = test_dir();
  // Positive control: enforce works here as it is (root), so the failure below is ours.
  if (::geteuid() == 0) {
    const auto ok = run_program({kBringup, "--max-deadline-miss-ratio", "1", "--transport", "sim", "--cycles", "50", "--rt", "enforce", "--report",
                                 (d / "ok.json").string()},
                                d, "enforce-ok", 30s);
    EXPECT_TRUE(ok.exit.exited && ok.exit.exit_code == 0) << "enforce fails even as root: " << ok.exit.describe() << "\n"
                                                          << ok.err;
  }
  for (const std::string& exe : {kMpc, kRobot}) {
    const fs::path report = d / "report.json";
    std::vector<std::string> argv{exe, "--rt", "enforce", "--report", report.string()};
    if (exe == kMpc)
      argv.insert(argv.end(), {"--transport", "fri", "--port", std::to_string(test_port(kPortEnforce)), "--duration", "1",
                               "--connect-timeout", "1"});
    else
      argv.insert(argv.end(), {"--client", "127.0.0.1:" + std::to_string(test_port(kPortEnforce)), "--duration", "1"});
    const auto r = run_program(argv, d, "enforce-fail", 30s, drop_realtime_permission);
    ASSERT_TRUE(r.exit.exited) << r.exit.describe();
    if (r.exit.exit_code == 126) GTEST_SKIP() << "cannot drop the real-time permission in the child (prctl/setrlimit)";
    EXPECT_EQ(r.exit.exit_code, 3) << exe << "\n" << r.err;
    EXPECT_NE(r.err.find("real-time set-up failed"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("sched_fifo"), std::string::npos) << "the message does not name the step:\n" << r.err;
    EXPECT_FALSE(fs::exists(report)) << exe << " wrote a report after a failed enforce set-up";
    EXPECT_LT(r.exit.elapsed.count(), 5.0);
    std::printf("[enforce failure] %s", r.err.c_str());
  }
  // The same in warn mode: the failure is printed, and the program runs.
  const auto w = run_program({kBringup, "--max-deadline-miss-ratio", "1", "--transport", "sim", "--cycles", "50", "--rt", "warn", "--report",
                              (d / "warn.json").string()},
                             d, "warn", 30s, drop_realtime_permission);
  ASSERT_TRUE(w.exit.exited) << w.exit.describe();
  EXPECT_EQ(w.exit.exit_code, 0) << w.err;
  EXPECT_NE(w.err.find("sched_fifo"), std::string::npos) << w.err;
  const json j = load_report(d / "warn.json");
  if (j.is_object()) {
    EXPECT_FALSE(j.at("rt").at("ok").get<bool>());
  }
}

// --threads: 1 or 2, anything else exit 2 naming the value. --threads 2 without a second allowed CPU (the
// child pinned to CPU 0 by sched_setaffinity before exec): refused with --rt enforce (exit 3, the message
// names the allowed CPUs), one thread with a warning with --rt warn. With a second CPU the node worker
// runs there and the report's `threads` section says so.
bool pin_to_cpu0() {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(0, &set);
  return ::sched_setaffinity(0, sizeof set, &set) == 0;
}

TEST(AppsCli, ThreadsOneOrTwoAndTwoNeedASecondCpu) {
  const fs::path d = test_dir();
  expect_rejected({kBringup, {"--transport", "sim", "--cycles", "10", "--threads", "3"}, "--threads 3 is not 1 or 2"}, d, 100);
  expect_rejected({kMpc, {"--threads", "0"}, "--threads 0 is not 1 or 2"}, d, 101);
  const std::vector<std::string> run{kBringup, "--max-deadline-miss-ratio", "1", "--transport", "sim", "--pace", "none",
                                     "--cycles", "300", "--threads", "2"};
  auto with = [&](std::vector<std::string> extra, const std::string& report) {
    std::vector<std::string> a = run;
    a.insert(a.end(), extra.begin(), extra.end());
    a.insert(a.end(), {"--report", (d / report).string()});
    return a;
  };
  const auto e = run_program(with({"--rt", "enforce", "--no-dma-latency"}, "enforce.json"), d, "threads-enforce", 30s, pin_to_cpu0);
  ASSERT_TRUE(e.exit.exited) << e.exit.describe();
  EXPECT_EQ(e.exit.exit_code, 3) << e.err;
  EXPECT_NE(e.err.find("--threads 2 refused (--rt enforce): no allowed CPU other than the controller's (allowed: 0"),
            std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(d / "enforce.json"));
  const auto w = run_program(with({"--rt", "warn"}, "warn.json"), d, "threads-warn", 60s, pin_to_cpu0);
  ASSERT_TRUE(w.exit.exited) << w.exit.describe();
  EXPECT_EQ(w.exit.exit_code, 0) << w.err;
  EXPECT_NE(w.err.find("warning: --threads 2: no allowed CPU other than the controller's"), std::string::npos) << w.err;
  const json jw = load_report(d / "warn.json");
  ASSERT_TRUE(jw.is_object());
  EXPECT_EQ(jw.at("threads").at("requested").get<int>(), 2);
  EXPECT_EQ(jw.at("threads").at("used").get<int>(), 1);
  if (::sysconf(_SC_NPROCESSORS_ONLN) < 2) GTEST_SKIP() << "one CPU: no second one for the worker";
  const auto two = run_program(with({"--rt", "warn", "--cpu", "0"}, "two.json"), d, "threads-two", 60s);
  ASSERT_TRUE(two.exit.exited) << two.exit.describe();
  EXPECT_EQ(two.exit.exit_code, 0) << two.err;
  const json j = load_report(d / "two.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("threads").at("used").get<int>(), 2);
  EXPECT_NE(j.at("threads").at("worker_cpu").get<int>(), 0);
  // Every tick that was not cut released the worker a job (its derivative phase); a cut tick may have
  // been cut before it (a loaded machine: the start-up solve runs on one thread, mpc.hpp).
  const long ticks = j.at("mpc_stats").at("ticks").get<long>(), cuts = j.at("mpc_stats").at("budget_cuts").get<long>();
  EXPECT_EQ(ticks, 300);
  EXPECT_GE(j.at("threads").at("jobs").get<long>(), std::max(1L, ticks - cuts));
  EXPECT_EQ(j.at("mpc_stats").at("worker_misses").get<long>(),
            j.at("threads").at("misses").get<long>());
}

// The drive bus programs where the kernel has no SocketCAN (this host): a clear error naming the
// socket and the interface, exit 4 (where SocketCAN exists, e.g. the HIL VM, they wait for the bus
// instead: not run here); bad options exit 2 naming them; the budget table needs no bus.
TEST(AppsCli, DriveBusProgramsWithoutSocketCan) {
  const fs::path d = test_dir();
  const auto budget = run_program({kDriveSim, "--print-budget"}, d, "budget", 20s);
  EXPECT_EQ(budget.exit.exit_code, 0);
  EXPECT_NE(budget.out.find("57.4 % of the period, limit 60 %"), std::string::npos) << budget.out;
  const auto no_if = run_program({kDriveSim, "--duration", "1"}, d, "no_if", 20s);
  EXPECT_EQ(no_if.exit.exit_code, 2);
  EXPECT_NE(no_if.err.find("--can-if is required"), std::string::npos) << no_if.err;
  const auto bad = run_program({kDriveSim, "--can-if", "vcan0", "--fault", "silent,node=9,start=1"}, d, "bad_fault", 20s);
  EXPECT_EQ(bad.exit.exit_code, 2);
  EXPECT_NE(bad.err.find("--fault: fault 'silent,node=9,start=1': 'node' must be a whole number in [1, 7]"),
            std::string::npos) << bad.err;
  if (::access("/proc/net/can/version", F_OK) == 0)  // the checks above ran; the rest needs a kernel without SocketCAN
    GTEST_SKIP() << "this kernel has SocketCAN (/proc/net/can/version exists): the programs would wait for "
                    "the bus instead of failing, so the no-SocketCAN error (exit 4) is not checked here";
  for (const std::string& prog : {kDriveSim, kMpc}) {
    std::vector<std::string> argv{prog, "--can-if", "vcan0", "--duration", "1", "--rt", "off"};
    if (prog == kMpc) argv.insert(argv.begin() + 1, {"--transport", "can"});
    const auto r = run_program(argv, d, "nocan", 30s);
    ASSERT_TRUE(r.exit.exited) << r.exit.describe();
    EXPECT_EQ(r.exit.exit_code, 4) << prog << ": " << r.err;
    EXPECT_NE(r.err.find("socket(PF_CAN, SOCK_RAW, CAN_RAW) for vcan0"), std::string::npos) << r.err;
  }
}

// --robot on the drive bus: iiwa-drive-sim simulates the robot's drives (the Panda's seven, the UR5's six,
// each with its task file), prints the UR5's six-drive budget, refuses another robot's task and takes a
// fault's node within the robot's nodes.
TEST(AppsCli, TheDriveBusProgramsTakeTheRobot) {
  const fs::path d = test_dir();
  const std::string panda_task = (fs::path(IIWA_TASK_FILE).parent_path() / "panda_pick_place.yaml").string();
  const std::string ur5_task = (fs::path(IIWA_TASK_FILE).parent_path() / "ur5_pick_place.yaml").string();
  const auto budget = run_program({kDriveSim, "--robot", "ur5", "--print-budget"}, d, "budget_ur5", 20s);
  EXPECT_EQ(budget.exit.exit_code, 0);
  EXPECT_NE(budget.out.find("ur5: 6 drives (nodes 1-6)"), std::string::npos) << budget.out;
  EXPECT_NE(budget.out.find("521.4 (52.1 % of the period, limit 60 %)"), std::string::npos) << budget.out;
  const auto ur5 = run_program({kDriveSim, "--robot", "ur5", "--can-if", "vcan0", "--duration", "1"}, d, "ur5_iiwa_task", 20s);
  EXPECT_EQ(ur5.exit.exit_code, 2) << "the built-in task is the iiwa's";
  EXPECT_NE(ur5.err.find("ur5"), std::string::npos) << ur5.err;
  const auto ur5_fault = run_program({kDriveSim, "--robot", "ur5", "--config", ur5_task, "--can-if", "vcan0", "--fault",
                                      "silent,node=7,start=1"}, d, "ur5_fault", 20s);
  EXPECT_EQ(ur5_fault.exit.exit_code, 2);
  EXPECT_NE(ur5_fault.err.find("'node' must be a whole number in [1, 6]"), std::string::npos) << ur5_fault.err;
  const auto wrong_task = run_program({kDriveSim, "--robot", "panda", "--can-if", "vcan0", "--duration", "1"}, d, "panda_iiwa_task", 20s);
  EXPECT_EQ(wrong_task.exit.exit_code, 2);
  EXPECT_NE(wrong_task.err.find("panda"), std::string::npos) << wrong_task.err;
  const auto bad = run_program({kDriveSim, "--robot", "panda", "--config", panda_task, "--can-if", "vcan0", "--fault",
                                "silent,node=8,start=1"}, d, "panda_fault", 20s);
  EXPECT_EQ(bad.exit.exit_code, 2);
  EXPECT_NE(bad.err.find("'node' must be a whole number in [1, 7]"), std::string::npos) << bad.err;
  if (::access("/proc/net/can/version", F_OK) == 0)
    GTEST_SKIP() << "this kernel has SocketCAN: the drives would wait for the bus instead of failing";
  // The Panda's plant and drives are built; only the sockets fail on this kernel.
  const auto panda = run_program({kDriveSim, "--robot", "panda", "--config", panda_task, "--can-if", "vcan0", "--duration",
                                  "1", "--rt", "off"}, d, "panda_nocan", 30s);
  EXPECT_EQ(panda.exit.exit_code, 4) << panda.err;
  EXPECT_NE(panda.err.find("drive 1: socket(PF_CAN, SOCK_RAW, CAN_RAW) for vcan0"), std::string::npos) << panda.err;
  // The UR5's six-joint plant and its drives are built likewise.
  const auto ur5_drives = run_program({kDriveSim, "--robot", "ur5", "--config", ur5_task, "--can-if", "vcan0", "--duration",
                                       "1", "--rt", "off"}, d, "ur5_nocan", 30s);
  EXPECT_EQ(ur5_drives.exit.exit_code, 4) << ur5_drives.err;
  EXPECT_NE(ur5_drives.err.find("drive 1: socket(PF_CAN, SOCK_RAW, CAN_RAW) for vcan0"), std::string::npos) << ur5_drives.err;
}

// --robot in the controller programs: iiwa-mpc masters the robot's bus (the UR5's six drives, the Panda's
// seven) with the controller of the robot's joint count, FRI only for the iiwa; iiwa-mpc-bringup runs the
// UR5 in-process and refuses a fault on a joint it does not have.
TEST(AppsCli, TheControllerProgramsTakeTheRobot) {
  const fs::path d = test_dir();
  const std::string panda_task = (fs::path(IIWA_TASK_FILE).parent_path() / "panda_pick_place.yaml").string();
  const std::string ur5_task = (fs::path(IIWA_TASK_FILE).parent_path() / "ur5_pick_place.yaml").string();
  // The bus master takes the UR5 (six joints) with its own task; the built-in task is the iiwa's.
  const auto mpc_ur5 = run_program({kMpc, "--robot", "ur5", "--transport", "can", "--can-if", "vcan0", "--rt", "off"}, d, "mpc_ur5", 20s);
  EXPECT_EQ(mpc_ur5.exit.exit_code, 2);
  EXPECT_NE(mpc_ur5.err.find("ur5"), std::string::npos) << mpc_ur5.err;
  EXPECT_EQ(mpc_ur5.err.find("7-joint"), std::string::npos) << mpc_ur5.err;
  // FRI is for the iiwa: another robot of seven joints or of six is refused naming why.
  const auto mpc_fri = run_program({kMpc, "--robot", "panda", "--config", panda_task, "--rt", "off"}, d, "mpc_panda_fri", 20s);
  EXPECT_EQ(mpc_fri.exit.exit_code, 2);
  EXPECT_NE(mpc_fri.err.find("FRI is KUKA's controller interface, for the iiwa"), std::string::npos) << mpc_fri.err;
  const auto ur5_fri = run_program({kMpc, "--robot", "ur5", "--config", ur5_task, "--transport", "fri", "--rt", "off"}, d, "mpc_ur5_fri", 20s);
  EXPECT_EQ(ur5_fri.exit.exit_code, 2);
  EXPECT_NE(ur5_fri.err.find("--transport fri: FRI is KUKA's controller interface, for the iiwa; robot 'ur5' runs over "
                             "--transport can"), std::string::npos) << ur5_fri.err;
  // The bring-up program runs the UR5's six-joint controller around its simulated arm.
  const auto ur5_sim = run_program({kBringup, "--robot", "ur5", "--config", ur5_task, "--transport", "sim", "--pace", "none",
                                    "--max-deadline-miss-ratio", "1", "--cycles", "300", "--rt", "off", "--report",
                                    (d / "ur5_sim.json").string()}, d, "ur5_sim", 60s);
  EXPECT_EQ(ur5_sim.exit.exit_code, 0) << ur5_sim.err;
  const json ur5_report = load_report(d / "ur5_sim.json");
  EXPECT_EQ(ur5_report["robot"], "ur5");
  EXPECT_EQ(ur5_report["guard"]["torque_limit"].size(), 6u);
  EXPECT_EQ(ur5_report["commanded_cycles"], 300);
  const auto ur5_spike = run_program({kBringup, "--robot", "ur5", "--config", ur5_task, "--transport", "sim", "--cycles", "10",
                                      "--rt", "off", "--inject-fault", "spike,start=0.001,joint=7"}, d, "ur5_spike", 20s);
  EXPECT_EQ(ur5_spike.exit.exit_code, 2);
  EXPECT_NE(ur5_spike.err.find("--inject-fault: fault 'spike,start=0.001,joint=7': 'joint' must be a whole number in [1, 6]"),
            std::string::npos) << ur5_spike.err;
  if (::access("/proc/net/can/version", F_OK) == 0)
    GTEST_SKIP() << "this kernel has SocketCAN: the masters would wait for the drives instead of failing";
  const auto mpc_panda = run_program({kMpc, "--robot", "panda", "--config", panda_task, "--transport", "can", "--can-if", "vcan0",
                                      "--duration", "1", "--rt", "off"}, d, "mpc_panda", 30s);
  EXPECT_EQ(mpc_panda.exit.exit_code, 4) << mpc_panda.err;
  EXPECT_NE(mpc_panda.err.find("the heartbeats of 7 drives (panda, nodes 1-7) on vcan0"), std::string::npos) << mpc_panda.err;
  const auto mpc_ur5_can = run_program({kMpc, "--robot", "ur5", "--config", ur5_task, "--transport", "can", "--can-if", "vcan0",
                                        "--duration", "1", "--rt", "off"}, d, "mpc_ur5_can", 30s);
  EXPECT_EQ(mpc_ur5_can.exit.exit_code, 4) << mpc_ur5_can.err;
  EXPECT_NE(mpc_ur5_can.err.find("the heartbeats of 6 drives (ur5, nodes 1-6) on vcan0"), std::string::npos) << mpc_ur5_can.err;
}

}  // namespace
}  // namespace apps_test
