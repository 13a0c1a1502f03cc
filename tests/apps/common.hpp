// Shared pieces of the program tests: the binaries' paths, a fresh folder per test, the report
// reader, the two programs' command lines and the checks of a good FRI session.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "process.hpp"

#ifndef IIWA_MPC_EXE
#error "IIWA_MPC_EXE must be defined (path of bin/iiwa-mpc)"
#endif
#ifndef IIWA_ROBOT_SIM_EXE
#error "IIWA_ROBOT_SIM_EXE must be defined (path of bin/iiwa-robot-sim)"
#endif

namespace apps_test {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

inline const std::string kMpc = IIWA_MPC_EXE;
inline const std::string kBringup = IIWA_MPC_BRINGUP_EXE;  // iiwa-mpc + the in-process arm and fault hooks
inline const std::string kRobot = IIWA_ROBOT_SIM_EXE;
inline const std::string kDriveSim = IIWA_DRIVE_SIM_EXE;

// Every test has its own UDP port (30300 + index) so parallel ctest runs never share one.
enum PortIndex : int {
  kPortLoopRobotFirst = 0,
  kPortLoopClientFirst,
  kPortNetns,
  kPortRobotTimeout,
  kPortRobotGone,
  kPortBadDatagrams,
  kPortOptions,
  kPortEnforce,
  kPortConfig,
  kPortVersion115,
  kPortVersion25,
  kPortVersion27,
  kPortPositionMode,
  kPortWrongVersion,
  kPortSafetyStop,
};
inline int test_port(PortIndex i) { return 30300 + static_cast<int>(i); }

// A fresh folder for one test: /tmp/iiwa-apps-<suite>.<test>-<pid>.
inline fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() /
                     (std::string("iiwa-apps-") + info->test_suite_name() + "." + info->name() + "-" +
                      std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The report as JSON; a null json (and a test failure) if missing or unparsable.
inline json load_report(const fs::path& p) {
  std::ifstream f(p);
  if (!f) {
    ADD_FAILURE() << "no report file " << p;
    return json();
  }
  try {
    return json::parse(f);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "report " << p << " is not JSON: " << e.what();
    return json();
  }
}

inline std::vector<std::string> client_args(int port, double duration_s, const fs::path& report,
                                            const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{kMpc,        "--transport",       "fri",  "--port",   std::to_string(port),
                             "--duration", std::to_string(duration_s), "--rt", "warn", "--report",
                             report.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  if (std::find(extra.begin(), extra.end(), "--connect-timeout") == extra.end()) a.insert(a.end(), {"--connect-timeout", "20"});
  // This VM (not an RT kernel) skips periods in scheduling stalls (0.1-1 % of the cycles measured):
  // the default 0.1 % allowance would call every run here degraded for the VM's sake. The tests
  // allow 5 % and judge interruptions of the session separately (expect_good_session).
  if (std::find(extra.begin(), extra.end(), "--max-deadline-miss-ratio") == extra.end())
    a.insert(a.end(), {"--max-deadline-miss-ratio", "0.05"});
  return a;
}

inline std::vector<std::string> robot_args(const std::string& host, int port, double duration_s, const fs::path& report,
                                           const std::vector<std::string>& extra = {}) {
  std::vector<std::string> a{kRobot, "--client", host + ":" + std::to_string(port), "--duration",
                             std::to_string(duration_s), "--rt", "warn", "--report", report.string()};
  a.insert(a.end(), extra.begin(), extra.end());
  // This VM (not an RT kernel) stalls processes for up to tens of ms: with the robot's defaults (a
  // 100-cycle quality window, 5 silent cycles to the safe hold) one stall ends the session. The
  // sessions here judge the quality over 400 cycles and time out after 20 silent cycles, unless a
  // test sets them (the timeout test does).
  auto has = [&](const char* opt) { return std::find(extra.begin(), extra.end(), opt) != extra.end(); };
  if (!has("--quality-window")) a.insert(a.end(), {"--quality-window", "400"});
  if (!has("--timeout-cycles")) a.insert(a.end(), {"--timeout-cycles", "20"});
  // The robot enforces its limits (its default, as KUKA's controller does): a safety stop ends commanding
  // for the run and the client's run is failed. These tests run with it, although this VM's stalls
  // interrupt commanding: the loop's task clock stands still while the robot takes no commands
  // (loop/cycle.hpp), so the MPC does not catch up with the task after an interruption.
  return a;
}

inline std::vector<std::string> in_netns(const std::string& ns, std::vector<std::string> argv) {
  argv.insert(argv.begin(), {"ip", "netns", "exec", ns});
  return argv;
}

// Until `p` wrote `needle` to stderr (true) or `timeout` passed / it ended (false).
inline bool wait_for_stderr(Process& p, const std::string& needle, std::chrono::duration<double> timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (p.err().find(needle) != std::string::npos) return true;
    if (!p.running()) return p.err().find(needle) != std::string::npos;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

inline std::uint64_t u64(const json& j, const char* k) { return j.at(k).get<std::uint64_t>(); }

// The numbers a test prints (ctest --output-on-failure / -V shows them).
inline void print_session_numbers(const std::string& what, const json& c, const json& r) {
  const json& m = c.at("messages");
  std::printf(
      "[%s] client: cycles %llu fresh %llu commanded %llu misses %llu | msgs sent %llu received %llu accepted %llu lost "
      "%llu late %llu malformed %llu ooo %llu dup %llu foreign %llu cycles_without_message %llu commands %llu replies "
      "%llu | wakeup p99 %.1f max %.1f us, compute p99 %.1f max %.1f us | ee_error_mm %s\n",
      what.c_str(), (unsigned long long)u64(c, "cycles"), (unsigned long long)u64(c, "fresh_cycles"),
      (unsigned long long)u64(c, "commanded_cycles"), (unsigned long long)u64(c, "deadline_misses"),
      (unsigned long long)u64(m, "sent"), (unsigned long long)u64(m, "received"), (unsigned long long)u64(m, "accepted"),
      (unsigned long long)u64(m, "lost"), (unsigned long long)u64(m, "late"), (unsigned long long)u64(m, "malformed"),
      (unsigned long long)u64(m, "out_of_order"), (unsigned long long)u64(m, "duplicate"),
      (unsigned long long)u64(m, "foreign"), (unsigned long long)u64(m, "cycles_without_message"),
      (unsigned long long)u64(m, "commands"), (unsigned long long)u64(m, "replies_without_torque"),
      c["wakeup_us"]["p99"].get<double>(), c["wakeup_us"]["max"].get<double>(), c["compute_us"]["p99"].get<double>(),
      c["compute_us"]["max"].get<double>(), c["ee_error_mm"].dump().c_str());
  std::printf(
      "[%s] robot: cycles %llu commands_received %llu active %llu hold %llu timeouts %llu safe_hold %llu bad_cycles %llu "
      "quality_drops %llu rejected %s final %s/%s misses %llu wakeup p99 %.1f max %.1f us\n",
      what.c_str(), (unsigned long long)u64(r, "cycles"), (unsigned long long)u64(r, "commands_received"),
      (unsigned long long)u64(r, "active_cycles"), (unsigned long long)u64(r, "hold_cycles"),
      (unsigned long long)u64(r, "timeouts"), (unsigned long long)u64(r, "safe_hold_entered"),
      (unsigned long long)u64(r, "bad_cycles"), (unsigned long long)u64(r, "quality_drops"),
      r.at("rejected").dump().c_str(), r.at("final_state").get<std::string>().c_str(),
      r.at("final_quality").get<std::string>().c_str(), (unsigned long long)u64(r, "deadline_misses"),
      r["wakeup_us"]["p99"].get<double>(), r["wakeup_us"]["max"].get<double>());
  std::fflush(stdout);
}

// The client's per-cycle CSV log (--log): the session state the robot reported in each cycle.
struct SessionLog {
  bool ok = false;
  std::vector<double> t;
  std::vector<int> state;
  int leaves_active = 0;  // COMMANDING_ACTIVE (4) -> another state: the robot's safe holds seen by the client
  int last_state = -1;
  // COMMANDING_ACTIVE in every cycle of [t0, t1] (robot time)?
  bool active_throughout(double t0, double t1) const {
    bool any = false;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t0 && t[i] <= t1) {
        any = true;
        if (state[i] != 4) return false;
      }
    return any;
  }
};
inline SessionLog read_session_log(const fs::path& csv) {
  SessionLog L;
  std::ifstream f(csv);
  std::string line;
  if (!std::getline(f, line)) return L;  // header: cycle,t,...,session_state,... (columns found by name)
  std::size_t t_col = 0, state_col = 0, n_cols = 0;
  {
    std::stringstream hs(line);
    std::string name;
    bool found_t = false, found_state = false;
    for (std::size_t i = 0; std::getline(hs, name, ','); ++i) {
      if (name == "t") t_col = i, found_t = true;
      if (name == "session_state") state_col = i, found_state = true;
    }
    if (!found_t || !found_state) return L;
    n_cols = std::max(t_col, state_col) + 1;
  }
  while (std::getline(f, line)) {
    std::vector<std::string> col;
    std::stringstream ss(line);
    std::string c;
    while (col.size() < n_cols && std::getline(ss, c, ',')) col.push_back(c);
    if (col.size() < n_cols) continue;
    const int st = std::stoi(col[state_col]);
    if (L.last_state == 4 && st != 4) ++L.leaves_active;
    L.t.push_back(std::stod(col[t_col]));
    L.state.push_back(st);
    L.last_state = st;
  }
  L.ok = !L.t.empty();
  return L;
}

// The pick-and-place half cycle (robot/tasks/pick_place.yaml: cycle_period 2 s): an arrival is due
// at the end of each.
inline constexpr double kHalfCycle = 1.0;

// Arrivals (after the first) that followed a whole half cycle of commanding. An arrival after a
// safe hold of the robot is not a statement about the controller.
inline std::vector<std::size_t> clean_arrivals(const json& c, const SessionLog& L) {
  std::vector<std::size_t> idx;
  const json& arr = c.at("arrivals");
  for (std::size_t i = 1; i < arr.size(); ++i) {
    const double t = arr[i].at("t").get<double>();
    if (L.active_throughout(t - kHalfCycle + 0.002, t)) idx.push_back(i);
  }
  return idx;
}

// Tracking of the pick-and-place task: every arrival after the first within 5 mm of its target.
// The bound: the closed-loop simulation of this task (weight_scale 1000, robot/tasks/pick_place.yaml)
// arrives within ~1-2 mm (tools/experiments; the in-process --transport sim run of the same binary:
// 2.4 mm for the first arrival from the start pose, then 0.9-1.1 mm; over FRI 1.0-2.5 mm measured);
// over FRI the loop sees the same plant one message later, so 5 mm leaves room for that and for the
// noisy VM's skipped cycles while still failing on an arm that is not tracking (the targets are
// 300 mm apart; a stale or wrong torque misses by tens of mm). The first arrival comes from the
// start pose and is excluded. `only`: the arrivals to check (default: all after the first).
inline void expect_tracking(const json& c, std::size_t min_arrivals = 2, const std::vector<std::size_t>* only = nullptr) {
  const json& arr = c.at("arrivals");
  ASSERT_GE(arr.size(), min_arrivals) << "too few arrivals to judge the tracking: " << arr.dump();
  for (std::size_t i = 1; i < arr.size(); ++i) {
    if (only && std::find(only->begin(), only->end(), i) == only->end()) continue;
    EXPECT_LT(arr[i].at("ee_error_mm").get<double>(), 5.0) << "arrival " << i << ": " << arr[i].dump();
  }
}

// The robot left COMMANDING_ACTIVE while the client ran (quality drop: more than 15 of the last 100
// cycles without a timely answer; or a timeout before the client's end), seen in both reports.
inline bool session_interrupted(const json& r, const SessionLog& L) {
  return r.value("quality_drops", 0) > 0 || r.value("timeouts", 0) > 1 || L.leaves_active > 0;
}

// Honest status: a session interrupted while the client ran (the robot left commanding, or the
// client lost the link for a moment) makes the run degraded, and the reasons say so; otherwise ok.
// Every drop the client's log shows is in its count.
inline void expect_status_honest(const json& c, const SessionLog& L) {
  const long long interrupted = c.at("session").at("commanding_interrupted").get<long long>();
  EXPECT_GE(interrupted, L.leaves_active);
  if (interrupted > 0) {
    EXPECT_EQ(c.at("status"), "degraded") << c.at("status_reasons").dump();
    EXPECT_NE(c.at("status_reasons").dump().find("commanding interruptions"), std::string::npos)
        << c.at("status_reasons").dump();
  } else {
    EXPECT_EQ(c.at("status"), "ok") << c.at("status_reasons").dump();
  }
}

// The client's message counters `m`: nothing lost, out of order, duplicated or failed to send, and
// (unless datagrams from other senders were injected) nothing malformed or foreign.
inline void expect_clean_message_counters(const json& m, bool foreign_expected) {
  EXPECT_EQ(u64(m, "lost"), 0u);
  EXPECT_EQ(u64(m, "out_of_order"), 0u);
  EXPECT_EQ(u64(m, "duplicate"), 0u);
  EXPECT_EQ(u64(m, "send_errors"), 0u);
  if (!foreign_expected) {
    EXPECT_EQ(u64(m, "malformed"), 0u);
    EXPECT_EQ(u64(m, "foreign"), 0u);
  }
}

// A connection loss means no accepted robot message for 50 ms (the client's timeout): on loopback
// only a stall of one of the processes does that (the robot's: nothing sent; the client's: nothing
// read, the messages wait in its socket). This VM has stalled processes for up to ~100 ms
// (wake-up maxima measured under load), so a loss is accepted only with that evidence in a report.
inline void expect_connection_losses_explained(const json& c, const json& r) {
  const auto losses = c.at("session").at("connection_losses").get<long long>();
  const double robot_wake_max_us = r.at("wakeup_us").at("max").get<double>();
  const double client_wake_max_us = c.at("wakeup_us").at("max").get<double>();
  if (losses > 0) {
    std::printf("[connection loss] %lld loss(es); wake-up max robot %.0f us, client %.0f us\n", losses, robot_wake_max_us,
                client_wake_max_us);
    EXPECT_GE(std::max(robot_wake_max_us, client_wake_max_us), 40000.0)
        << "a connection loss without a stall of >= 40 ms in either process";
    EXPECT_LE(losses, 2);
  }
}

// Counters across the two reports. Every datagram the client received came from one robot cycle
// (or, with injection, from the test's foreign socket).
inline void expect_message_counters_agree(const json& c, const json& r, bool foreign_expected) {
  const json& m = c.at("messages");
  EXPECT_LE(u64(m, "accepted"), u64(r, "cycles"));
  if (!foreign_expected) {
    EXPECT_LE(u64(m, "received"), u64(r, "cycles"));
  }
  // The client answers every accepted message once: commands (torque) + replies without torque.
  EXPECT_EQ(u64(m, "sent"), u64(m, "commands") + u64(m, "replies_without_torque"));
  EXPECT_EQ(u64(m, "commands"), u64(c, "commanded_cycles"));
  // The robot's commands_received counts every valid answer (torque or not; fri/src/robot_session.cpp
  // on_command). The robot outlived the client, so all answers reached it; slack 2 for an answer
  // still in flight or reflecting a sequence older than the robot's 4-message window after a stall.
  const auto sent = static_cast<long long>(u64(m, "sent"));
  const auto got = static_cast<long long>(u64(r, "commands_received"));
  EXPECT_LE(got, sent);
  EXPECT_GE(got, sent - 2) << "robot accepted " << got << " of the client's " << sent << " answers";
  for (const char* k : {"malformed", "foreign", "duplicate", "position"})
    EXPECT_EQ(r.at("rejected").at(k), 0) << "robot rejected." << k;
}

// Torque applied by the robot: one active cycle per torque command, plus the cycles it kept the
// last torque before a timeout (< timeout-cycles each) and minus the few commands that came after
// their cycle (a late command is used from the next cycle on, or replaced by a newer one).
inline void expect_active_cycles_match_commands(const json& c, const json& r) {
  const json& m = c.at("messages");
  EXPECT_GT(u64(r, "active_cycles"), 0u);
  // The robot reuses the last torque (until its timeout) only in cycles the client did not answer in
  // time: the client's missed periods and cycles without a message bound that surplus.
  const double slack = 0.02 * static_cast<double>(u64(m, "commands")) + 10 +
                       static_cast<double>(u64(c, "deadline_misses") + u64(m, "cycles_without_message"));
  EXPECT_NEAR(static_cast<double>(u64(r, "active_cycles")), static_cast<double>(u64(m, "commands")), slack);
}

// A session without a drop: exactly one timeout (the client's end; none during the run), the client
// ended commanding, and the tracking holds.
inline void expect_uninterrupted_session(const json& c, const json& r, const SessionLog& L) {
  EXPECT_EQ(u64(r, "timeouts"), 1u);
  EXPECT_EQ(u64(r, "safe_hold_entered"), 1u);
  EXPECT_EQ(c.at("session").at("final_state"), "COMMANDING_ACTIVE");
  // Only arrivals after a whole half cycle of commanding say something about the controller: a
  // stall at the start delays COMMANDING_ACTIVE (the robot's quality window must fill first).
  const auto clean = clean_arrivals(c, L);
  ASSERT_FALSE(clean.empty()) << "no arrival after a whole half cycle of commanding";
  expect_tracking(c, 2, &clean);
}

// A session with drops: every one accounted for in both reports, and the tracking holds for the
// arrivals after a whole half cycle of commanding.
inline void expect_interruptions_accounted_for(const json& c, const json& r, const SessionLog& L) {
  // Every safe hold of the robot is one the client saw (a message leaving COMMANDING_ACTIVE),
  // plus the final one after the client's end if it was still commanding then.
  const int final_hold = L.last_state == 4 ? 1 : 0;
  EXPECT_EQ(u64(r, "safe_hold_entered"), static_cast<std::uint64_t>(L.leaves_active + final_hold));
  // Every drop, the final one included, is the robot's own doing: a timeout or a quality drop (when
  // the client stops after a stall already filled the quality window, the quality can fall first).
  EXPECT_EQ(u64(r, "timeouts") + u64(r, "quality_drops"), static_cast<std::uint64_t>(L.leaves_active + final_hold))
      << "each safe hold must come from a timeout or a quality drop";
  const auto clean = clean_arrivals(c, L);
  std::printf("[interrupted session] robot quality_drops %d timeouts %d safe_hold %d, client saw %d drops; %zu of %zu "
              "arrivals after a whole commanding half cycle\n",
              r.value("quality_drops", 0), r.value("timeouts", 0), r.value("safe_hold_entered", 0), L.leaves_active,
              clean.size(), c.at("arrivals").size() - 1);
  ASSERT_FALSE(clean.empty()) << "no arrival after a whole half cycle of commanding: cannot judge the tracking";
  expect_tracking(c, 2, &clean);
}

// A good session seen from both ends; the robot outlived the client (so it saw its commands stop).
// `foreign_expected`: datagrams from other senders were injected (the bad-datagram test).
//
// On this noisy VM a burst of scheduling stalls of either process (robot wake-up p99.9 of 1-2.7 ms
// measured) makes the robot drop out of commanding now and then (safe hold), exactly as a KUKA
// controller would on a bad link. Such a run is still checked: every drop must be accounted for in
// both reports, and the tracking is asserted for the arrivals that followed a whole half cycle of
// commanding (at least one). Without a drop, the strict form: exactly one timeout (the client's end).
inline void expect_good_session(const json& c, const json& r, const fs::path& csv, bool foreign_expected = false) {
  ASSERT_TRUE(c.is_object() && r.is_object());
  const SessionLog L = read_session_log(csv);
  ASSERT_TRUE(L.ok) << "no client log " << csv;
  expect_status_honest(c, L);
  EXPECT_EQ(c.at("stop_reason"), "completed");
  EXPECT_GT(u64(c, "commanded_cycles"), 0u);
  expect_clean_message_counters(c.at("messages"), foreign_expected);
  expect_connection_losses_explained(c, r);
  EXPECT_EQ(c.at("fallback_ticks"), 0);
  expect_message_counters_agree(c, r, foreign_expected);
  expect_active_cycles_match_commands(c, r);
  EXPECT_EQ(u64(r, "sim_faults"), 0u);
  // The robot ran on after the client stopped: it is no longer commanding, in the safe hold.
  EXPECT_NE(r.at("final_state"), "COMMANDING_ACTIVE");
  EXPECT_GE(u64(r, "safe_hold_entered"), 1u);
  if (!session_interrupted(r, L)) {
    expect_uninterrupted_session(c, r, L);
  } else {
    expect_interruptions_accounted_for(c, r, L);
  }
}

}  // namespace apps_test
