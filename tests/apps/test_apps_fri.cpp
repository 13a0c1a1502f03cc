// iiwa-mpc against iiwa-robot-sim as two processes over UDP (loopback and two network namespaces),
// the in-process loop's allocation/page-fault check, the robot's timeout after a client crash, a
// robot that disappears, and bad datagrams injected while running. Real processes, real sockets,
// real SCHED_FIFO when run as root (RUN_SERIAL in CTest). The VM is noisy: no assertion on late
// counts or latency numbers (they are printed).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fri/codec.hpp>
#include <functional>
#include <random>

#include "common.hpp"

namespace apps_test {
namespace {

// Client duration of the two-process runs; the robot runs longer (kRobotExtra s after the client's
// loop ends) so it sees the client's commands stop.
constexpr double kClientDuration = 4.5;  // arrivals at 1..4 s: room for a late start on this VM
constexpr double kRobotExtra = 2.5;  // client start-up (init solve) + the timeout seen + margin

struct PairResult {
  json client, robot;
  ExitInfo client_exit, robot_exit;
  bool robot_outlived_client = false;
  std::string client_err, robot_err;
};

struct PairHooks {
  std::function<void()> before_robot;  // client first: after the client is waiting, before the robot starts
  std::function<void()> during;        // after both started (returns before the client's end)
};

// Starts the two programs (`robot_first` or the client first, `gap` apart), waits for the client,
// checks the robot is still running then, and waits for the robot.
PairResult run_pair_once(const fs::path& dir, const std::vector<std::string>& client, const std::vector<std::string>& robot,
                         bool robot_first, const PairHooks& hooks = {}, std::chrono::milliseconds gap = 300ms) {
  PairResult r;
  for (const char* f : {"client.json", "robot.json", "client.csv"}) fs::remove(dir / f);
  Process c, rb;
  auto start_c = [&] { EXPECT_TRUE(c.start(client, dir / "client.out", dir / "client.err")); };
  auto start_r = [&] { EXPECT_TRUE(rb.start(robot, dir / "robot.out", dir / "robot.err")); };
  if (robot_first) {
    start_r();
    std::this_thread::sleep_for(gap);
    start_c();
  } else {
    start_c();
    // The client is up and waiting (its socket is bound) before the robot starts.
    EXPECT_TRUE(wait_for_stderr(c, "waiting for the robot", 10s)) << c.err();
    if (hooks.before_robot) hooks.before_robot();
    std::this_thread::sleep_for(gap);
    start_r();
  }
  if (hooks.during) hooks.during();
  r.client_exit = c.wait_for(std::chrono::duration<double>(kClientDuration + 30));
  r.robot_outlived_client = rb.running();
  r.robot_exit = rb.wait_for(std::chrono::duration<double>(kClientDuration + kRobotExtra + 30));
  r.client_err = c.err();
  r.robot_err = rb.err();
  r.client = load_report(dir / "client.json");
  r.robot = load_report(dir / "robot.json");
  return r;
}

// A run in which no arrival followed a whole half cycle of commanding (the robot dropped out of
// commanding in every half cycle, or reached it late) cannot show the tracking: it is repeated once
// (printed). See expect_good_session for why drops happen on this VM.
std::string unjudgeable(const PairResult& r, const fs::path& csv) {
  if (!r.robot.is_object() || !r.client.is_object()) return {};
  const SessionLog L = read_session_log(csv);
  if (!L.ok || !clean_arrivals(r.client, L).empty()) return {};
  return "robot quality_drops " + r.robot["quality_drops"].dump() + ", timeouts " + r.robot["timeouts"].dump() +
         ", client commanded " + r.client["commanded_cycles"].dump() + " of " + r.client["fresh_cycles"].dump() +
         " cycles";
}

PairResult run_pair(const fs::path& dir, const std::vector<std::string>& client, const std::vector<std::string>& robot,
                    bool robot_first, const PairHooks& hooks = {}) {
  PairResult r = run_pair_once(dir, client, robot, robot_first, hooks);
  if (const std::string why = unjudgeable(r, dir / "client.csv"); !why.empty()) {
    std::printf("[retry] no arrival after a whole half cycle of commanding (%s); robot wake-up p99.9 %s us: once more\n",
                why.c_str(), r.robot["wakeup_us"]["p999"].dump().c_str());
    print_session_numbers("unjudgeable attempt", r.client, r.robot);
    r = run_pair_once(dir, client, robot, robot_first, hooks);
  }
  return r;
}

// The client exits 0 (ok) or 5 (degraded: an interrupted session, judged by expect_good_session).
void expect_clean_exits(const PairResult& r) {
  EXPECT_TRUE(r.client_exit.exited && (r.client_exit.exit_code == 0 || r.client_exit.exit_code == 5))
      << "client: " << r.client_exit.describe() << "\n" << r.client_err;
  EXPECT_TRUE(r.robot_exit.exited && r.robot_exit.exit_code == 0)
      << "robot: " << r.robot_exit.describe() << "\n" << r.robot_err;
  EXPECT_TRUE(r.robot_outlived_client) << "the robot ended before the client: the timeout checks mean nothing";
}

// ------------------------------------------------------------------------------------------------
TEST(AppsLoopback, RobotFirst) {
  const fs::path d = test_dir();
  const int port = test_port(kPortLoopRobotFirst);
  const auto r = run_pair(d, client_args(port, kClientDuration, d / "client.json", {"--log", (d / "client.csv").string()}),
                          robot_args("127.0.0.1", port, kClientDuration + kRobotExtra, d / "robot.json"), true);
  expect_clean_exits(r);
  expect_good_session(r.client, r.robot, d / "client.csv");
  if (r.client.is_object() && r.robot.is_object()) print_session_numbers("loopback robot first", r.client, r.robot);
}

TEST(AppsLoopback, ClientFirst) {
  const fs::path d = test_dir();
  const int port = test_port(kPortLoopClientFirst);
  const auto r = run_pair(d, client_args(port, kClientDuration, d / "client.json", {"--log", (d / "client.csv").string()}),
                          robot_args("127.0.0.1", port, kClientDuration + kRobotExtra, d / "robot.json"), false);
  expect_clean_exits(r);
  expect_good_session(r.client, r.robot, d / "client.csv");
  if (r.client.is_object() && r.robot.is_object()) print_session_numbers("loopback client first", r.client, r.robot);
}

// ------------------------------------------------------------------------------------------------
// The two programs against each other in every FRI version (layout and framing of 1.15, 2.5, 2.7),
// with IO values configured in the robot's FRI session (one of each type, as a KUKA configuration
// with IO sends them in every message): a good session, nothing malformed on either side.
class AppsFriVersion : public ::testing::TestWithParam<std::pair<const char*, PortIndex>> {};

TEST_P(AppsFriVersion, TheProgramsInteroperate) {
  const auto [version, port_index] = GetParam();
  const fs::path d = test_dir();
  const int port = test_port(port_index);
  const auto r = run_pair(
      d, client_args(port, kClientDuration, d / "client.json", {"--log", (d / "client.csv").string(), "--fri-version", version}),
      robot_args("127.0.0.1", port, kClientDuration + kRobotExtra, d / "robot.json",
                 {"--fri-version", version, "--io", "Gripper:bool:out", "--io", "Force:analog:in=1.5", "--io",
                  "Counter:digital:in=7"}),
      true);
  expect_clean_exits(r);
  expect_good_session(r.client, r.robot, d / "client.csv");
  ASSERT_TRUE(r.client.is_object() && r.robot.is_object());
  EXPECT_EQ(r.client.at("session").at("fri_version"), version);
  EXPECT_EQ(r.robot.at("fri_version"), version);
  EXPECT_EQ(r.robot.at("malformed_by_reason").size(), 0u) << r.robot.at("malformed_by_reason").dump();
  EXPECT_EQ(r.client.at("messages").at("malformed_by_reason").size(), 0u);
  print_session_numbers(version, r.client, r.robot);
}

INSTANTIATE_TEST_SUITE_P(Versions, AppsFriVersion,
                         ::testing::Values(std::make_pair("1.15", kPortVersion115), std::make_pair("2.5", kPortVersion25),
                                           std::make_pair("2.7", kPortVersion27)),
                         [](const auto& info) { return std::string(info.param.first == std::string("1.15") ? "V1_15"
                                                                   : info.param.first == std::string("2.5")  ? "V2_5"
                                                                                                             : "V2_7"); });

// A robot whose FRI session asks for JOINT_POSITION: iiwa-mpc (a torque controller) refuses to
// command and says why; the robot servos to its own interpolator position (the arm holds); failed.
TEST(AppsFriMode, PositionModeIsRefusedWithTheReason) {
  const fs::path d = test_dir();
  const int port = test_port(kPortPositionMode);
  Process rb, c;
  ASSERT_TRUE(c.start(client_args(port, 2.5, d / "client.json"), d / "client.out", d / "client.err"));
  ASSERT_TRUE(wait_for_stderr(c, "waiting for the robot", 10s)) << c.err();
  ASSERT_TRUE(rb.start(robot_args("127.0.0.1", port, 5, d / "robot.json", {"--command-mode", "position"}), d / "robot.out",
                       d / "robot.err"));
  const ExitInfo ce = c.wait_for(30s);
  rb.signal(SIGINT);
  rb.wait_for(10s);
  EXPECT_TRUE(ce.exited && ce.exit_code == 1) << ce.describe() << "\n" << c.err();
  const json j = load_report(d / "client.json");
  const json r = load_report(d / "robot.json");
  ASSERT_TRUE(j.is_object() && r.is_object());
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(u64(j, "commanded_cycles"), 0u);
  const json& refused = j.at("session").at("command_mode_refused");
  EXPECT_GT(refused.at("cycles").get<long>(), 1000);
  EXPECT_NE(refused.at("reason").get<std::string>().find("JOINT_POSITION"), std::string::npos);
  EXPECT_NE(refused.at("reason").get<std::string>().find("TORQUE"), std::string::npos);
  EXPECT_EQ(r.at("rejected").at("mode"), 0);  // nothing the robot had to refuse was sent
  // The robot's servo held the start pose: end effector where it started (0.380, -0.020, 1.090) m.
  const auto& ee = r.at("ee_position");
  EXPECT_NEAR(ee[0].get<double>(), 0.380, 2e-3);
  EXPECT_NEAR(ee[2].get<double>(), 1.090, 2e-3);
}

// The client configured for another version than the robot's: nothing decodes, the start-up ends
// with an error that names the reason and the option to check.
TEST(AppsFriMode, WrongVersionIsNamedAtStartUp) {
  const fs::path d = test_dir();
  const int port = test_port(kPortWrongVersion);
  Process rb, c;
  ASSERT_TRUE(rb.start(robot_args("127.0.0.1", port, 6, d / "robot.json", {"--fri-version", "2.7"}), d / "robot.out",
                       d / "robot.err"));
  ASSERT_TRUE(c.start(client_args(port, 2, d / "client.json", {"--fri-version", "1.15", "--connect-timeout", "2"}),
                      d / "client.out", d / "client.err"));
  const ExitInfo ce = c.wait_for(20s);
  rb.signal(SIGINT);
  rb.wait_for(10s);
  EXPECT_TRUE(ce.exited && ce.exit_code == 4) << ce.describe();
  EXPECT_NE(c.err().find("did not decode as FRI 1.15"), std::string::npos) << c.err();
  EXPECT_NE(c.err().find("WrongFraming"), std::string::npos) << c.err();
  EXPECT_NE(c.err().find("--fri-version"), std::string::npos) << c.err();
}

// ------------------------------------------------------------------------------------------------
// Two network namespaces joined by a veth pair: the robot in one, the client in the other, a real
// (virtual) Ethernet link and IP routing between them instead of loopback.
class NetnsPair {
 public:
  NetnsPair() {
    const std::string id = std::to_string(::getpid());
    robot_ns_ = "iiwa-robot-" + id;
    client_ns_ = "iiwa-ctrl-" + id;
    subnet_ = "10.77." + std::to_string(::getpid() % 250 + 1);
    const std::string va = "iwr" + std::to_string(::getpid() % 1000000), vb = "iwc" + std::to_string(::getpid() % 1000000);
    const std::vector<std::vector<std::string>> steps{
        {"ip", "netns", "add", robot_ns_},
        {"ip", "netns", "add", client_ns_},
        {"ip", "link", "add", va, "netns", robot_ns_, "type", "veth", "peer", "name", vb, "netns", client_ns_},
        {"ip", "-n", robot_ns_, "addr", "add", subnet_ + ".1/24", "dev", va},
        {"ip", "-n", client_ns_, "addr", "add", subnet_ + ".2/24", "dev", vb},
        {"ip", "-n", robot_ns_, "link", "set", va, "up"},
        {"ip", "-n", client_ns_, "link", "set", vb, "up"},
        {"ip", "-n", robot_ns_, "link", "set", "lo", "up"},
        {"ip", "-n", client_ns_, "link", "set", "lo", "up"},
    };
    for (const auto& s : steps) {
      const fs::path tmp = fs::temp_directory_path();
      const auto res = run_program(s, tmp, "iiwa-apps-netns-" + id, 10s);
      if (!res.exit.exited || res.exit.exit_code != 0) {
        std::string cmd;
        for (const auto& a : s) cmd += a + " ";
        error_ = cmd + "-> " + res.exit.describe() + ": " + res.err;
        return;
      }
    }
    ok_ = true;
  }
  ~NetnsPair() {  // also after a failed set-up or a failed test: deleting a namespace deletes its veth end
    for (const auto& ns : {robot_ns_, client_ns_})
      run_program({"ip", "netns", "delete", ns}, fs::temp_directory_path(), "iiwa-apps-netns-del-" + std::to_string(::getpid()), 10s);
  }
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  const std::string& robot_ns() const { return robot_ns_; }
  const std::string& client_ns() const { return client_ns_; }
  std::string robot_ip() const { return subnet_ + ".1"; }
  std::string client_ip() const { return subnet_ + ".2"; }

 private:
  std::string robot_ns_, client_ns_, subnet_, error_;
  bool ok_ = false;
};

TEST(AppsNetns, VethPair) {
  if (::geteuid() != 0) GTEST_SKIP() << "network namespaces need root (ip netns add); running as uid " << ::geteuid();
  NetnsPair net;
  if (!net.ok()) GTEST_SKIP() << "cannot set up the network namespaces: " << net.error();
  const fs::path d = test_dir();
  const int port = test_port(kPortNetns);
  const auto r = run_pair(d,
                          in_netns(net.client_ns(), client_args(port, kClientDuration, d / "client.json",
                                                                {"--bind", net.client_ip(), "--log", (d / "client.csv").string()})),
                          in_netns(net.robot_ns(), robot_args(net.client_ip(), port, kClientDuration + kRobotExtra,
                                                              d / "robot.json")),
                          true);
  expect_clean_exits(r);
  expect_good_session(r.client, r.robot, d / "client.csv");
  if (r.client.is_object()) {
    // The peer the client locked onto is the robot's namespace address (not loopback).
    EXPECT_EQ(r.client["session"]["robot"].get<std::string>().rfind(net.robot_ip() + ":", 0), 0u)
        << r.client["session"].dump();
    if (r.robot.is_object()) print_session_numbers("netns veth", r.client, r.robot);
  }
}

// ------------------------------------------------------------------------------------------------
// The running loop after warm-up: no operator new, no page fault, no heap growth (in-process sim,
// so the check is about the controller loop itself; 5000 steady cycles).
TEST(AppsRealtime, SimLoopAllocatesNothingAndTakesNoPageFaultAfterWarmup) {
  const fs::path d = test_dir();
  // --max-deadline-miss-ratio: this VM skips periods in scheduling stalls (see client_args).
  const auto res = run_program({kBringup, "--transport", "sim", "--cycles", "6000", "--warmup-cycles", "1000", "--rt", "warn",
                                "--report", (d / "sim.json").string(), "--log", (d / "sim.csv").string(),
                                "--max-deadline-miss-ratio", "0.05"},
                               d, "sim", 60s);
  ASSERT_TRUE(res.exit.exited && res.exit.exit_code == 0) << res.exit.describe() << "\n" << res.err;
  const json j = load_report(d / "sim.json");
  ASSERT_TRUE(j.is_object());
  std::printf("[sim 6000 cycles] page_faults %s allocations %s (whole loop %s) heap delta %s misses %s rt.ok %s\n",
              j["page_faults"].dump().c_str(), j["allocations"].dump().c_str(), j["allocations_whole_loop"].dump().c_str(),
              j["heap_in_use_delta_bytes"].dump().c_str(), j["deadline_misses"].dump().c_str(), j["rt"]["ok"].dump().c_str());
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_EQ(u64(j, "cycles"), 6000u);
  EXPECT_EQ(j.at("page_faults").at("scope"), "loop thread, after warm-up");
  EXPECT_EQ(u64(j, "allocations"), 0u);
  EXPECT_EQ(j.at("page_faults").at("minor"), 0);
  EXPECT_EQ(j.at("page_faults").at("major"), 0);
  EXPECT_EQ(j.at("heap_in_use_delta_bytes"), 0);
  if (::geteuid() == 0) {
    // As root the set-up (mlockall, prefault, SCHED_FIFO) must have worked; otherwise the fault
    // counts above would not mean what they say.
    EXPECT_TRUE(j.at("rt").at("ok").get<bool>()) << j.at("rt").dump(2);
  }
  expect_tracking(j);
  EXPECT_EQ(j.at("log").at("dropped"), 0);
  EXPECT_EQ(j.at("log").at("written"), 6000);
}

// ------------------------------------------------------------------------------------------------
// The client crashes (SIGKILL) while commanding: the robot stops applying its torque after
// --timeout-cycles and enters the safe hold.
TEST(AppsRobot, TimeoutAfterClientCrashEntersSafeHold) {
  const fs::path d = test_dir();
  const int port = test_port(kPortRobotTimeout);
  Process rb, c;
  ASSERT_TRUE(rb.start(robot_args("127.0.0.1", port, 4.0, d / "robot.json", {"--timeout-cycles", "5"}), d / "robot.out",
                       d / "robot.err"));
  ASSERT_TRUE(c.start(client_args(port, 20, d / "client.json"), d / "client.out", d / "client.err"));
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(c.running()) << c.err();
  c.signal(SIGKILL);
  const ExitInfo ce = c.wait_for(5s);
  EXPECT_FALSE(ce.exited);
  EXPECT_EQ(ce.signal, SIGKILL);
  const ExitInfo re = rb.wait_for(30s);
  ASSERT_TRUE(re.exited && re.exit_code == 0) << re.describe() << "\n" << rb.err();
  const json r = load_report(d / "robot.json");
  ASSERT_TRUE(r.is_object());
  std::printf("[robot timeout] %s\n", r.dump().substr(0, 600).c_str());
  EXPECT_GT(u64(r, "active_cycles"), 0u) << "the robot never applied a command: the crash came before commanding";
  EXPECT_GE(u64(r, "timeouts"), 1u);
  EXPECT_GE(u64(r, "safe_hold_entered"), 1u);
  EXPECT_NE(r.at("final_state"), "COMMANDING_ACTIVE");
  EXPECT_EQ(r.at("final_state"), "MONITORING_WAIT");
  EXPECT_EQ(r.at("final_quality"), "POOR");  // nothing answers any more
  // After the crash the robot held (damped) for the rest of its run (~2.5 s of its 4 s).
  EXPECT_GT(u64(r, "hold_cycles"), 2000u);
}

// ------------------------------------------------------------------------------------------------
// The robot's safety controller, end to end: a 400 N push on the end effector while commanding drives
// a joint past its velocity limit; the robot stops the arm (braking, brakes closed), its FRI session
// leaves COMMANDING_ACTIVE for good and reports the safety state; the client sees it, stops commanding
// and calls the run failed (exit 1), naming the safety stop.
TEST(AppsRobot, ASafetyStopEndsCommandingAndFailsTheRun) {
  const fs::path d = test_dir();
  const int port = test_port(kPortSafetyStop);
  Process rb, c;
  ASSERT_TRUE(c.start(client_args(port, 3.0, d / "client.json"), d / "client.out", d / "client.err"));
  ASSERT_TRUE(rb.start(robot_args("127.0.0.1", port, 4.0, d / "robot.json", {"--safety", "enforce", "--push", "1.0,0.2,0,0,400"}),
                       d / "robot.out", d / "robot.err"));
  const ExitInfo ce = c.wait_for(40s);
  const ExitInfo re = rb.wait_for(40s);
  ASSERT_TRUE(re.exited && re.exit_code == 0) << re.describe() << "\n" << rb.err();
  EXPECT_TRUE(ce.exited && ce.exit_code == 1) << ce.describe() << "\n" << c.err();
  const json r = load_report(d / "robot.json");
  const json cl = load_report(d / "client.json");
  ASSERT_TRUE(r.is_object() && cl.is_object());
  std::printf("[safety stop] robot %s\n[safety stop] client %s %s\n", r.at("safety").dump().substr(0, 700).c_str(),
              cl.at("status").dump().c_str(), cl.at("status_reasons").dump().c_str());
  const json& s = r.at("safety");
  EXPECT_EQ(s.at("mode"), "enforce");
  EXPECT_EQ(u64(r, "safety_stops"), 1u);
  EXPECT_TRUE(s.at("stopped").get<bool>());
  ASSERT_TRUE(s.at("stop").is_object());
  EXPECT_GE(s.at("stop").at("t").get<double>(), 1.0);  // during the push, not before
  EXPECT_GT(std::abs(s.at("stop").at("ratio").get<double>()), 1.0);
  EXPECT_FALSE(s.at("brakes_closed_t").is_null()) << "the arm did not brake to standstill";
  EXPECT_EQ(r.at("safety_state"), "SAFETY_STOP_LEVEL_1");
  EXPECT_NE(r.at("final_state"), "COMMANDING_ACTIVE");
  EXPECT_NE(r.at("final_state"), "COMMANDING_WAIT");
  EXPECT_EQ(u64(r, "unguarded_torques_received"), 0u);
  bool logged = false;
  for (const json& h : r.at("safe_holds")) logged |= h.at("reason") == "safety_stop";
  EXPECT_TRUE(logged) << r.at("safe_holds").dump();
  // The client: failed, the stop named, the robot's state seen.
  EXPECT_EQ(cl.at("status"), "failed");
  EXPECT_NE(cl.at("status_reasons").dump().find("robot safety stop"), std::string::npos) << cl.at("status_reasons").dump();
  EXPECT_EQ(u64(cl.at("session"), "robot_safety_stops"), 1u);
  EXPECT_EQ(cl.at("session").at("robot_safety_state"), "SAFETY_STOP_LEVEL_1");
}

// ------------------------------------------------------------------------------------------------
// The robot disappears (SIGKILL): the client notices the silence, ends the run itself within a
// few seconds: status failed, stop reason connection_lost, exit code 1.
TEST(AppsClient, RobotGoneEndsRunWithConnectionLost) {
  const fs::path d = test_dir();
  const int port = test_port(kPortRobotGone);
  Process rb, c;
  ASSERT_TRUE(c.start(client_args(port, 60, d / "client.json", {"--lost-timeout", "0.5"}), d / "client.out",
                      d / "client.err"));
  ASSERT_TRUE(wait_for_stderr(c, "waiting for the robot", 10s)) << c.err();
  ASSERT_TRUE(rb.start(robot_args("127.0.0.1", port, 60, d / "robot.json"), d / "robot.out", d / "robot.err"));
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(rb.running()) << rb.err();
  rb.signal(SIGKILL);
  const auto killed = std::chrono::steady_clock::now();
  rb.wait_for(5s);
  const ExitInfo ce = c.wait_for(10s);
  const double after_kill = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  ASSERT_FALSE(ce.timed_out) << "the client did not end within 10 s of the robot's death\n" << c.err();
  std::printf("[robot gone] client ended %.2f s after the robot was killed (lost-timeout 0.5 s)\n", after_kill);
  EXPECT_LT(after_kill, 3.0);
  EXPECT_TRUE(ce.exited);
  EXPECT_EQ(ce.exit_code, 1) << c.err();
  const json j = load_report(d / "client.json");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_EQ(j.at("stop_reason"), "connection_lost");
  EXPECT_GE(j.at("session").at("connection_losses").get<int>(), 1);
  EXPECT_GE(j.at("session").at("commanding_interrupted").get<int>(), 1);
  EXPECT_GT(u64(j, "commanded_cycles"), 0u);
  EXPECT_NE(c.err().find("connection_lost"), std::string::npos) << c.err();
}

// ------------------------------------------------------------------------------------------------
// Datagrams from a third socket to the client's port while it runs.
class Injector {
 public:
  Injector() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  ~Injector() { ::close(fd_); }
  bool send(int port, const std::uint8_t* p, std::size_t n) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const auto r = ::sendto(fd_, p, n, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    if (r == static_cast<ssize_t>(n)) ++sent_;
    return r == static_cast<ssize_t>(n);
  }
  // Whatever came back to this socket (a client that answered a foreign sender).
  int received() {
    int n = 0;
    std::array<std::uint8_t, 2048> buf;
    while (::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT) > 0) ++n;
    return n;
  }
  int sent() const { return sent_; }

 private:
  int fd_ = -1;
  int sent_ = 0;
};

// A well-formed monitoring message (COMMANDING_ACTIVE, excellent quality, a plausible sequence)
// at the start pose of the task.
std::vector<std::uint8_t> monitoring_message(std::uint32_t seq) {
  fri::MonitoringData m{};
  m.sequence = seq;
  m.reflected_sequence = seq;
  m.session_state = fri::SessionState::CommandingActive;
  m.quality = fri::Quality::Excellent;
  m.send_period_ms = 1;
  m.measured_joint_position = {0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0};
  m.measured_torque = {};
  m.has_ipo_joint_position = true;
  m.ipo_joint_position = m.measured_joint_position;
  m.client_command_mode = fri::ClientCommandMode::Torque;
  m.has_timestamp = true;
  m.timestamp_sec = 1;
  std::vector<std::uint8_t> out(fri::kMaxMonitoringMessageSize);
  std::size_t len = 0;
  EXPECT_EQ(fri::encode_monitoring(fri::Version::V1_15, m, out, len), fri::EncodeStatus::Ok);
  out.resize(len);
  return out;
}

// Truncations of `valid` that the decoder rejects (a cut after the last required field would still
// be a valid message, and the client would rightly lock onto its sender).
std::vector<std::size_t> rejected_truncations(const std::vector<std::uint8_t>& valid) {
  std::vector<std::size_t> bad_cuts;
  for (std::size_t n = 1; n < valid.size(); ++n) {
    fri::MonitoringData tmp;
    if (fri::decode_monitoring(fri::Version::V1_15, std::span<const std::uint8_t>(valid.data(), n), tmp) !=
        fri::DecodeStatus::Ok)
      bad_cuts.push_back(n);
  }
  return bad_cuts;
}

// Bad datagrams to the client's port from a third socket (fixed seed), and how many of each kind
// were sent.
struct BadDatagramInjection {
  int port;
  std::vector<std::uint8_t> valid = monitoring_message(5000);
  std::vector<std::size_t> bad_cuts = rejected_truncations(valid);
  std::unique_ptr<Injector> inj;
  std::mt19937 rng;
  int malformed_before_lock = 0, foreign = 0, oversized = 0, answered_foreign = 0;

  explicit BadDatagramInjection(int p) : port(p) {}

  std::vector<std::uint8_t> garbage(std::size_t n) {
    std::vector<std::uint8_t> g(n);
    for (auto& b : g) b = static_cast<std::uint8_t>(rng());
    return g;
  }

  // Before any robot: garbage and truncated monitoring messages must be rejected and must not make
  // the client lock onto their sender (the robot started next must still be accepted).
  void before_robot() {
    inj = std::make_unique<Injector>();
    rng.seed(12345);
    malformed_before_lock = foreign = oversized = answered_foreign = 0;
    for (int i = 0; i < 10; ++i) {
      const auto g = garbage(1 + rng() % 200);
      malformed_before_lock += inj->send(port, g.data(), g.size());
      malformed_before_lock += inj->send(port, valid.data(), bad_cuts[rng() % bad_cuts.size()]);
    }
  }

  // While commanding: bursts of garbage, truncated valid bytes and well-formed COMMANDING_ACTIVE
  // monitoring messages from the foreign socket, and oversized (4000-byte) datagrams, over ~2 s;
  // then whatever the client answered to the foreign socket.
  void during() {
    std::this_thread::sleep_for(800ms);  // commanding by now
    const std::vector<std::uint8_t> big = garbage(4000);
    for (int burst = 0; burst < 20; ++burst) {
      for (int i = 0; i < 5; ++i) {
        const auto g = garbage(1 + rng() % 1400);
        foreign += inj->send(port, g.data(), g.size());
        foreign += inj->send(port, valid.data(), 1 + rng() % (valid.size() - 1));
        const auto v = monitoring_message(100000 + static_cast<std::uint32_t>(burst * 10 + i));
        foreign += inj->send(port, v.data(), v.size());
      }
      oversized += inj->send(port, big.data(), big.size());
      std::this_thread::sleep_for(100ms);
    }
    answered_foreign = inj->received();
  }
};

// The client's report `cj` against what was injected, and the robot's report `rj`.
void expect_bad_datagrams_counted(const json& cj, const json& rj, const BadDatagramInjection& bad) {
  const json& m = cj.at("messages");
  // Counted: before the lock everything invalid is malformed; after it, every datagram of another
  // sender is foreign (dropped unread), except the oversized ones, which the transport drops as
  // truncated (malformed) before the sender is looked at.
  EXPECT_EQ(u64(m, "malformed"), static_cast<std::uint64_t>(bad.malformed_before_lock + bad.oversized));
  EXPECT_EQ(u64(m, "foreign"), static_cast<std::uint64_t>(bad.foreign));
  EXPECT_GT(u64(m, "malformed"), 0u);
  EXPECT_GT(u64(m, "foreign"), 0u);
  // Accepted only the robot's messages.
  EXPECT_LE(u64(m, "accepted"), u64(rj, "cycles"));
  EXPECT_EQ(u64(m, "received"),
            u64(m, "accepted") + u64(m, "foreign") + static_cast<std::uint64_t>(bad.malformed_before_lock));
  // The client locked onto the robot, not onto the injector (bound to an ephemeral port of 127.0.0.1).
  EXPECT_EQ(cj["session"]["robot"].get<std::string>().rfind("127.0.0.1:", 0), 0u);
  // Nothing was answered to the foreign sender: no torque (and no reply) came from its messages.
  EXPECT_EQ(bad.answered_foreign, 0);
}

TEST(AppsClient, BadDatagramsAreCountedAndChangeNothing) {
  const fs::path d = test_dir();
  const int port = test_port(kPortBadDatagrams);
  BadDatagramInjection bad(port);
  ASSERT_GT(bad.bad_cuts.size(), bad.valid.size() / 2);
  PairHooks hooks;
  hooks.before_robot = [&] { bad.before_robot(); };
  hooks.during = [&] { bad.during(); };
  const auto r = run_pair(d, client_args(port, kClientDuration, d / "client.json", {"--log", (d / "client.csv").string()}),
                          robot_args("127.0.0.1", port, kClientDuration + kRobotExtra, d / "robot.json"), false, hooks);
  expect_clean_exits(r);
  const json& cj = r.client;
  const json& rj = r.robot;
  ASSERT_TRUE(cj.is_object() && rj.is_object());
  print_session_numbers("bad datagrams", cj, rj);
  std::printf("[bad datagrams] injected: %d before the lock, %d foreign while running, %d oversized\n",
              bad.malformed_before_lock, bad.foreign, bad.oversized);
  ASSERT_EQ(bad.oversized, 20);
  ASSERT_EQ(bad.foreign, 300);
  expect_bad_datagrams_counted(cj, rj, bad);
  // The session, the robot's commands and the tracking are as without the injection.
  expect_good_session(cj, rj, d / "client.csv", /*foreign_expected=*/true);
}

}  // namespace
}  // namespace apps_test
