// What the reviewers check in the HIL run's summary.json (hil.plan wrote it: tools/hil/run.sh, the
// whole plan in Debian's PREEMPT_RT kernel under qemu). The values are the guest's own reports; guest
// timings are functional evidence only, so no latency or speed bound is asserted here, only that the
// figures exist, are consistent, and that the functional outcomes hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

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
                           "watchdog_test", "drive_loss_test"}) {
    ASSERT_TRUE(s.at("steps").contains(step)) << step;
    EXPECT_TRUE(s.at("steps").at(step).at("ok").get<bool>()) << step << ": " << s.at("steps").at(step).dump();
    EXPECT_TRUE(fs::exists(kOut / "guest" / "steps" / step / "status.json")) << step;
  }
  EXPECT_TRUE(s.at("host_problems").empty()) << s.at("host_problems").dump();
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
  EXPECT_EQ(names, (std::vector<std::string>{"iiwa-mpc", "iiwa-robot-sim", "iiwa-drive-sim"}));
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

TEST_F(HilSummary, TcgSlowdownMeasuredAndTheChoiceFollowsIt) {
  const json& t = s.at("tick");
  const double factor = s.at("tcg_slowdown").get<double>();
  EXPECT_GT(factor, 0.0);
  EXPECT_NEAR(factor, t.at("guest_compute_p50_us").get<double>() / t.at("host_compute_p50_us").get<double>(), 0.01);
  // The rule: the highest rate whose period holds `margin` times the (horizon-scaled) tick median measured in the guest.
  const json& g = s.at("guest_loop");
  const double rate = g.at("rate_hz").get<double>();
  const double est = t.at("guest_compute_p50_us").get<double>() * g.at("horizon").get<double>() / t.at("horizon").get<double>();
  EXPECT_NEAR(g.at("estimated_tick_p50_us").get<double>(), est, 0.1);
  const double margin = g.at("margin").get<double>();
  EXPECT_LE(margin * est, 1e6 / rate);
  if (rate < 1000 && g.at("horizon") == t.at("horizon")) {
    const double faster = rate >= 500 ? 1000 : rate >= 250 ? 500 : rate >= 200 ? 250 : 200;
    EXPECT_GT(margin * est, 1e6 / faster) << "a faster rate would have fit";
  }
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

// The drive bus in the VM: iiwa-mpc --transport can and iiwa-drive-sim as two processes over vcan.
TEST_F(HilSummary, DriveBusCleanConsistentAndTracking) {
  const json& c = s.at("can");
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

}  // namespace
