// What the reviewers check in the HIL run's summary.json (hil.plan wrote it: tools/hil/run.sh, the
// whole plan in Debian's PREEMPT_RT kernel under qemu). The values are the guest's own reports; guest
// timings are functional evidence only, so no latency or speed bound is asserted here, only that the
// figures exist, are consistent, and that the functional outcomes hold. HilRateChoice: the tcg_slowdown
// step's choice of loop rate and horizon on known tick figures, on this host (no VM, no hil.plan).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "run_command.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kOut = fs::path(HIL_TEST_DIR) / "plan";

json load(const fs::path& p) {
  std::ifstream f(p);
  if (!f) return json();
  return json::parse(f, nullptr, false);
}

class HilSummary : public ::testing::Test {
 protected:
  void SetUp() override {
    s = load(kOut / "summary.json");
    ASSERT_TRUE(s.is_object()) << "no readable " << kOut / "summary.json" << " (did hil.plan run?)";
  }
  json s;
};

TEST_F(HilSummary, StatusOkAndEveryStepPassed) {
  EXPECT_EQ(s.at("status"), "ok") << s.at("failed_steps").dump();
  for (const char* step : {"kernel", "binaries", "rt_setup", "vcan_fd", "tcg_slowdown", "fri", "jitter", "can",
                           "can_ur5", "watchdog_test", "drive_loss_test", "wcet"}) {
    ASSERT_TRUE(s.at("steps").contains(step)) << step;
    EXPECT_TRUE(s.at("steps").at(step).at("ok").get<bool>()) << step << ": " << s.at("steps").at(step).dump();
    EXPECT_TRUE(fs::exists(kOut / "guest" / "steps" / step / "status.json")) << step;
  }
  EXPECT_TRUE(s.at("host_problems").empty()) << s.at("host_problems").dump();
}

// The wcet step: every condition the one-vCPU guest allows is measured from the static iiwa-wcet (the
// interference ones are recorded as not measured); on the instruction-counted clock the forced worst
// path costs several times the normal tick, and the budget cuts it.
TEST_F(HilSummary, WcetStepMeasuresTheForcedWorstPath) {
  std::map<std::string, json> by;
  for (const json& c : s.at("wcet").at("conditions")) by[c.at("condition").get<std::string>()] = c;
  for (const char* c : {"warm", "cold", "worst", "worst-budget", "cut"}) {
    ASSERT_TRUE(by.count(c)) << c;
    ASSERT_TRUE(by[c].at("measured").get<bool>()) << c;
    EXPECT_GT(by[c].at("ns").at("tick").at("max").get<double>(), 0.0) << c;
  }
  const auto median = [&](const char* c) { return by[c].at("ns").at("tick").at("median").get<double>(); };
  EXPECT_GT(median("worst"), 3.0 * median("warm"));
  EXPECT_LT(median("worst-budget"), median("worst"));
  EXPECT_LT(median("cut"), median("worst-budget"));
}

TEST_F(HilSummary, DebiansPreemptRtKernel) {
  const json& k = s.at("kernel");
  EXPECT_NE(k.at("release").get<std::string>().find("-rt-amd64"), std::string::npos) << k.dump();
  EXPECT_NE(k.at("version").get<std::string>().find("PREEMPT_RT"), std::string::npos) << k.dump();
  EXPECT_EQ(k.at("package").get<std::string>(), "linux-image-" + k.at("release").get<std::string>());
  EXPECT_TRUE(s.at("preempt_rt").get<bool>());
  EXPECT_GT(s.at("boot").at("to_shell_s").get<double>(), 0.0);
}

TEST_F(HilSummary, SameStaticBinaries) {
  EXPECT_TRUE(s.at("binaries_identical").get<bool>());
  const json b = load(kOut / "guest" / "steps" / "binaries" / "result.json");
  ASSERT_TRUE(b.is_object());
  std::vector<std::string> names;
  for (const json& e : b.at("binaries")) names.push_back(e.at("name").get<std::string>());
  EXPECT_EQ(names, (std::vector<std::string>{"iiwa-mpc", "iiwa-mpc-bringup", "iiwa-robot-sim", "iiwa-drive-sim", "iiwa-wcet"}));
  for (const json& e : b.at("binaries")) {
    EXPECT_EQ(e.at("sha256"), e.at("host_sha256")) << e.dump();
    EXPECT_TRUE(e.at("static").get<bool>()) << e.dump();
  }
}

TEST_F(HilSummary, RtSetupEveryStepOkInEnforceMode) {
  const json& r = s.at("rt_setup");
  EXPECT_EQ(r.at("mode"), "enforce");
  EXPECT_TRUE(r.at("ok").get<bool>());
  const std::set<std::string> want{"mlockall", "malloc_no_trim", "prefault_stack", "prefault_heap",
                                   "cpu_affinity", "sched_fifo", "dma_latency"};
  std::set<std::string> got;
  for (const auto& [name, v] : r.at("steps").items()) {
    got.insert(name);
    EXPECT_EQ(v, "ok") << name;
  }
  EXPECT_EQ(got, want);
}

TEST_F(HilSummary, FriSessionCleanAndTracking) {
  const json& f = s.at("fri");
  EXPECT_TRUE(f.at("reached_commanding_active").get<bool>());
  EXPECT_EQ(f.at("status"), "ok");
  const json& m = f.at("messages");
  EXPECT_GT(m.at("sent").get<long long>(), 0);
  EXPECT_GT(m.at("received").get<long long>(), 0);
  EXPECT_EQ(m.at("lost"), 0);
  EXPECT_EQ(m.at("malformed"), 0);
  int judged = 0;
  for (const json& a : f.at("arrivals"))
    if (a.at("judged").get<bool>()) {
      ++judged;
      EXPECT_LT(a.at("ee_error_mm").get<double>(), f.at("ee_error_bound_mm").get<double>()) << a.dump();
    }
  EXPECT_GE(judged, 2) << f.at("arrivals").dump();
  // The loop ran at what the tcg_slowdown step chose.
  EXPECT_EQ(f.at("rate_hz").get<double>(), s.at("guest_loop").at("rate_hz").get<double>());
  EXPECT_EQ(f.at("horizon"), s.at("guest_loop").at("horizon"));
}

TEST_F(HilSummary, VcanFdRoundTrip) {
  EXPECT_TRUE(s.at("vcan_fd_roundtrip").get<bool>());
  EXPECT_EQ(s.at("vcan").at("mtu"), 72);
  EXPECT_TRUE(s.at("vcan").at("fd_refused_at_mtu_16").get<bool>());
}

// The measured figures and the choice's invariants; whether the choice is the rule's is HilRateChoice
// below (known tick figures through the same step, outcomes computed by hand).
TEST_F(HilSummary, TcgSlowdownMeasuredAndTheChoiceFits) {
  const json& t = s.at("tick");
  const double factor = s.at("tcg_slowdown").get<double>();
  EXPECT_GT(factor, 0.0);
  EXPECT_NEAR(factor, t.at("guest_compute_p50_us").get<double>() / t.at("host_compute_p50_us").get<double>(), 0.01);
  const json& g = s.at("guest_loop");
  EXPECT_EQ(g.at("chosen_by"), "measurement") << g.dump();
  const double rate = g.at("rate_hz").get<double>();
  EXPECT_TRUE((std::set<double>{1000, 500, 250, 200, 100, 50, 40}.contains(rate))) << g.dump();
  const double n0 = t.at("horizon").get<double>(), h = g.at("horizon").get<double>();
  EXPECT_TRUE(h == n0 || (h < n0 && (h == 20 || h == 15 || h == 10))) << g.dump() << " task horizon " << n0;
  const double est = t.at("guest_compute_p50_us").get<double>() * h / n0;
  EXPECT_NEAR(g.at("estimated_tick_p50_us").get<double>(), est, 0.1);
  EXPECT_EQ(g.at("margin").get<double>(), 2.5);
  EXPECT_LE(2.5 * est, 1e6 / rate) << "the chosen period does not hold 2.5 x the tick median";
}
TEST_F(HilSummary, CyclictestAndLoopFigures) {
  for (const char* k : {"cyclictest", "loop"}) {
    const json& j = s.at(k);
    EXPECT_GT(j.at("count").get<long long>(), 0) << k;
    EXPECT_LE(j.at("p50").get<double>(), j.at("p99").get<double>()) << k;
    EXPECT_LE(j.at("p99").get<double>(), j.at("max").get<double>()) << k;
  }
  EXPECT_TRUE(fs::exists(kOut / "guest" / "steps" / "jitter" / "jitter" / "table.md"));
  EXPECT_NE(s.at("timing_note").get<std::string>().find("functional evidence"), std::string::npos);
}

// A drive-bus step's section (steps/can.sh): clean, consistent and tracking.
void expect_drive_bus_ok(const json& c) {
  EXPECT_EQ(c.at("status"), "ok") << c.at("status_reasons").dump();
  EXPECT_EQ(c.at("lost"), 0);
  EXPECT_GT(c.at("frames_sent").get<long long>(), 0);
  EXPECT_GT(c.at("frames_received").get<long long>(), 0);
  EXPECT_TRUE(c.at("counters_consistent").get<bool>());
  EXPECT_GE(c.at("unknown_id").get<long long>(), 2) << "the injected frames are counted";
  EXPECT_GE(c.at("unknown_node").get<long long>(), 1);
  EXPECT_GE(c.at("malformed").get<long long>(), 2);
  EXPECT_LE(c.at("bus_load_percent").get<double>(), c.at("bus_load_budget_percent").get<double>());
  EXPECT_LE(c.at("bus_load_budget_percent").get<double>(), 60.0);
  EXPECT_LT(c.at("quantisation").at("worst_percent_of_smallest_effort").get<double>(), 1.0);
  EXPECT_TRUE(c.at("stop").is_null()) << c.at("stop").dump();
  EXPECT_EQ(c.at("bus_log").at("not_in_candump"), 0);
  EXPECT_TRUE(c.at("bus_log").at("format_ok").get<bool>());
  for (const json& d : c.at("drives")) {
    EXPECT_EQ(d.at("watchdog_trips"), 0) << d.dump();
    EXPECT_EQ(d.at("malformed"), 1) << d.dump();
  }
  int judged = 0;
  for (const json& a : c.at("arrivals"))
    if (a.at("judged").get<bool>()) {
      ++judged;
      EXPECT_LT(a.at("ee_error_mm").get<double>(), c.at("ee_error_bound_mm").get<double>()) << a.dump();
    }
  EXPECT_GE(judged, 2) << c.at("arrivals").dump();
  EXPECT_EQ(c.at("allocations"), 0);
}

// The drive bus in the VM: iiwa-mpc --transport can and iiwa-drive-sim as two processes over vcan.
TEST_F(HilSummary, DriveBusCleanConsistentAndTracking) { expect_drive_bus_ok(s.at("can")); }

// The same for the UR5: its six-joint controller masters its six drives (nodes 1-6).
TEST_F(HilSummary, TheUr5sSixDriveBusCleanConsistentAndTracking) {
  const json& c = s.at("can_ur5");
  expect_drive_bus_ok(c);
  EXPECT_EQ(c.at("robot"), "ur5");
  EXPECT_EQ(c.at("drive_sim_robot"), "ur5");
  EXPECT_EQ(c.at("node_count"), 6);
  EXPECT_EQ(c.at("drive_sim_drives"), 6);
  EXPECT_EQ(c.at("drives").size(), 6u);
}

TEST_F(HilSummary, ControllerDeathQuickStopsEveryDriveWithinFiveCycles) {
  const json& w = s.at("watchdog_test");
  EXPECT_TRUE(w.at("ok").get<bool>()) << w.dump();
  EXPECT_LE(w.at("quick_stop_cycles_max").get<double>(), 5.0);
  EXPECT_LE(w.at("emcy_after_cycles_max").get<double>(), 5.0);
  EXPECT_EQ(w.at("drives").size(), 7u);
}

TEST_F(HilSummary, ASilentDriveIsDetectedWithinItsHeartbeatTimeout) {
  const json& d = s.at("drive_loss_test");
  EXPECT_TRUE(d.at("ok").get<bool>()) << d.dump();
  EXPECT_EQ(d.at("joint"), "A4");
  EXPECT_LE(d.at("detection_cycles").get<double>(), d.at("heartbeat_timeout_cycles").get<double>() + 1.0);
  EXPECT_EQ(d.at("others").size(), 6u);
}


// The rate rule of the tcg_slowdown step (tools/hil/steps/tcg_slowdown.sh, documented there): at the
// task's horizon the highest of 1000, 500, 250, 200, 100, 50, 40 Hz whose period holds 2.5 times the
// tick median measured in the guest; only if none fits, 20, 15, 10 nodes (the median scaled with N);
// else the step fails. Each case runs the real plan runner with that one step on this host
// (tools/hil/run-plan.sh --steps tcg_slowdown), iiwa-mpc-bringup replaced by fixtures/tick_bin/iiwa-mpc-bringup, which
// reports the given tick figures; the expected outcomes are worked out by hand in each case. No VM.
struct Choice {
  int exit_code;
  std::string output;
  json summary;
  std::string plan_env;  // what the later steps read (HIL_RATE, HIL_HORIZON)
};

Choice choose(const std::string& name, double p50_us, int horizon, double host_p50_us) {
  const fs::path d = fs::path(HIL_TEST_DIR) / "rate-choice" / name;
  fs::remove_all(d);
  fs::create_directories(d / "host");
  // The p99 is 3x the median: a rule on the p99 instead of the median chooses differently in every case.
  std::ofstream(d / "tick.json") << json{{"compute_us", {{"p50", p50_us}, {"p99", 3 * p50_us}}},
                                         {"horizon", horizon}, {"deadline_misses", 0}}.dump();
  std::ofstream(d / "host" / "tick.json") << json{{"compute_us", {{"p50", host_p50_us}}}, {"horizon", horizon}}.dump();
  const fs::path plan = fs::path(HIL_RUN).parent_path() / "run-plan.sh";
  const auto r = testing_support::run_command(
      "env -u HIL_LOOP_RATE -u HIL_LOOP_HORIZON HIL_FIXTURE_TICK=" + (d / "tick.json").string() + " " + plan.string() +
      " --bin " HIL_FIXTURE_DIR "/tick_bin --out " + (d / "out").string() + " --host-ref " + (d / "host").string() +
      " --steps tcg_slowdown");
  std::ifstream env(d / "out" / "plan.env");
  return {r.exit_code, r.output, load(d / "out" / "summary.json"),
          std::string(std::istreambuf_iterator<char>(env), std::istreambuf_iterator<char>())};
}

void expect_choice(const Choice& c, int rate_hz, int horizon, double est_us) {
  ASSERT_TRUE(c.summary.is_object()) << c.output;
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(c.summary.value("status", ""), "ok") << c.summary.dump();
  const json g = c.summary.value("guest_loop", json::object());
  EXPECT_EQ(g.value("rate_hz", 0), rate_hz) << c.summary.dump();
  EXPECT_EQ(g.value("horizon", 0), horizon) << c.summary.dump();
  EXPECT_DOUBLE_EQ(g.value("estimated_tick_p50_us", 0.0), est_us) << c.summary.dump();
  EXPECT_EQ(g.value("chosen_by", ""), "measurement") << c.summary.dump();
  const std::string want = "HIL_RATE=" + std::to_string(rate_hz) + "\nHIL_HORIZON=" + std::to_string(horizon) + "\n";
  EXPECT_EQ(c.plan_env, want) << "the rate and horizon the later steps run at";
}

// 2.5 x 150 us = 375 us <= 1000 us: 1000 Hz at the task's 30 nodes. Slowdown 150 / 50 = 3.00.
TEST(HilRateChoice, AFastTickRunsAt1000Hz) {
  const Choice c = choose("fast", 150, 30, 50);
  expect_choice(c, 1000, 30, 150.0);
  EXPECT_DOUBLE_EQ(c.summary.value("tcg_slowdown", 0.0), 3.0) << c.summary.dump();
}

// 2.5 x 1000 us = 2500 us: more than the 1000 and 2000 us periods, within 4000 us: only 250 Hz (and
// slower) fits, at 30 nodes. Slowdown 1000 / 40 = 25.00.
TEST(HilRateChoice, OnlyTheQuarterRateFits) {
  const Choice c = choose("quarter", 1000, 30, 40);
  expect_choice(c, 250, 30, 1000.0);
  EXPECT_DOUBLE_EQ(c.summary.value("tcg_slowdown", 0.0), 25.0) << c.summary.dump();
}

// The boundary: 2.5 x 400 us = 1000 us is exactly the 1 ms period: it fits (period >= margin x median);
// 400.5 us (1001.25 us) no longer does: 500 Hz.
TEST(HilRateChoice, APeriodOfExactlyTheMarginFits) {
  expect_choice(choose("edge", 400, 30, 40), 1000, 30, 400.0);
  expect_choice(choose("edge-over", 400.5, 30, 40), 500, 30, 400.5);
}

// 2.5 x 12000 us = 30000 us: not even 40 Hz (25000 us) at 30 nodes; at 20 nodes the median scales to
// 8000 us, 2.5 x 8000 = 20000 us = the 50 Hz period: 50 Hz, 20 nodes.
TEST(HilRateChoice, ShorterHorizonOnlyWhenNoRateFitsTheTasks) {
  expect_choice(choose("shorter", 12000, 30, 100), 50, 20, 8000.0);
}

// 40000 us at 30 nodes, 13333.3 us at 10: 2.5 x 13333.3 = 33333 us > 25000 us: nothing fits, the step
// fails naming why, and no rate is passed on.
TEST(HilRateChoice, NothingFitsFailsTheStep) {
  const Choice c = choose("none", 40000, 30, 100);
  EXPECT_NE(c.exit_code, 0) << c.output;
  ASSERT_TRUE(c.summary.is_object()) << c.output;
  EXPECT_EQ(c.summary.value("status", ""), "failed") << c.summary.dump();
  const json st = c.summary.at("steps").at("tcg_slowdown");
  EXPECT_FALSE(st.at("ok").get<bool>()) << st.dump();
  EXPECT_NE(st.at("reason").get<std::string>().find("even 40 Hz with 10 nodes does not fit"), std::string::npos)
      << st.dump();
  EXPECT_FALSE(c.summary.contains("guest_loop")) << c.summary.dump();
  EXPECT_EQ(c.plan_env.find("HIL_RATE"), std::string::npos) << c.plan_env;
}

}  // namespace
