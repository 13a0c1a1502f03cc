// Real-time set-up: validation messages, Off (nothing changes), Enforce with an invalid setting
// (fails naming the step, changes nothing), Warn (records the failure, continues), the report
// lines and the JSON form. Every set-up that may change scheduling runs on its own thread so the
// test process itself stays SCHED_OTHER.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "rt/cpu_set.hpp"
#include "rt/setup.hpp"
#include "rt/setup_json.hpp"

// The sanitizer builds skip the memory-locking steps (rt/src/setup.cpp says why).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizerBuild = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitizerBuild = true;
#else
constexpr bool kSanitizerBuild = false;
#endif
#else
constexpr bool kSanitizerBuild = false;
#endif

namespace {

const rt::RtStep* find_step(const rt::RtSetupReport& r, std::string_view name) {
  for (const rt::RtStep& s : r.steps)
    if (s.name == name) return &s;
  return nullptr;
}

int current_policy() {
  int policy = -1;
  sched_param sp{};
  ::pthread_getschedparam(::pthread_self(), &policy, &sp);
  return policy;
}

// Runs setup_realtime on a fresh thread; returns the report and that thread's policy afterwards.
std::pair<rt::RtSetupReport, int> setup_on_thread(const rt::RtConfig& c) {
  std::pair<rt::RtSetupReport, int> out;
  std::thread t([&] {
    out.first = rt::setup_realtime(c);
    out.second = current_policy();
  });
  t.join();
  return out;
}

rt::RtConfig gentle(rt::RtMode mode) {
  rt::RtConfig c;
  c.mode = mode;
  c.priority = 1;
  c.prefault_heap_bytes = 1 << 20;
  c.prefault_stack_bytes = 64 * 1024;
  c.dma_latency = false;
  return c;
}

TEST(RtSetup, ValidateNamesTheStepAndTheRange) {
  rt::RtConfig c;
  EXPECT_TRUE(rt::validate(c).empty());
  c.priority = 100;
  c.cpu = 999;
  const auto issues = rt::validate(c);
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].step, "sched_fifo");
  EXPECT_NE(issues[0].message.find("1..99"), std::string::npos);
  EXPECT_EQ(issues[1].step, "cpu_affinity");
  EXPECT_NE(issues[1].message.find("999"), std::string::npos);
  EXPECT_NE(issues[1].message.find(std::to_string(rt::cpu_count()) + " CPUs"), std::string::npos);
  c = rt::RtConfig{};
  c.priority = 0;
  c.cpu = -2;
  EXPECT_EQ(rt::validate(c).size(), 2u);
  c = rt::RtConfig{};
  c.prefault_stack_bytes = std::size_t{1} << 40;
  ASSERT_EQ(rt::validate(c).size(), 1u);
  EXPECT_EQ(rt::validate(c)[0].step, "prefault_stack");
}

TEST(RtSetup, OffSkipsEveryStepAndChangesNothing) {
  rt::RtConfig c;
  c.mode = rt::RtMode::Off;
  c.priority = 100;  // not even validated in Off mode
  const auto [r, policy] = setup_on_thread(c);
  EXPECT_TRUE(r.ok);
  EXPECT_FALSE(r.must_abort());
  EXPECT_EQ(r.steps.size(), 7u);
  for (const rt::RtStep& s : r.steps) {
    EXPECT_TRUE(s.skipped) << s.name;
    EXPECT_FALSE(s.achieved) << s.name;
    EXPECT_NE(s.detail.find("skipped"), std::string::npos);
  }
  EXPECT_EQ(policy, SCHED_OTHER);
  EXPECT_TRUE(rt::failure_lines(r).empty());
}

TEST(RtSetup, EnforceWithPriority100FailsAtSchedFifoBeforeChangingAnything) {
  rt::RtConfig c = gentle(rt::RtMode::Enforce);
  c.priority = 100;
  const auto [r, policy] = setup_on_thread(c);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.must_abort());
  EXPECT_EQ(r.error.rfind("sched_fifo:", 0), 0u) << r.error;
  ASSERT_NE(find_step(r, "sched_fifo"), nullptr);
  EXPECT_TRUE(find_step(r, "sched_fifo")->failed());
  for (const rt::RtStep& s : r.steps)
    if (s.name != "sched_fifo") {
      EXPECT_TRUE(s.skipped) << s.name;  // nothing attempted
    }
  EXPECT_EQ(policy, SCHED_OTHER);
}

TEST(RtSetup, EnforceWithCpu999FailsNamingCpuAffinity) {
  rt::RtConfig c = gentle(rt::RtMode::Enforce);
  c.cpu = 999;
  const auto [r, policy] = setup_on_thread(c);
  EXPECT_TRUE(r.must_abort());
  EXPECT_EQ(r.error.rfind("cpu_affinity:", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("999"), std::string::npos);
  EXPECT_EQ(policy, SCHED_OTHER);
}

TEST(RtSetup, WarnRecordsTheFailedStepAndRunsTheOthers) {
  rt::RtConfig c = gentle(rt::RtMode::Warn);
  c.cpu = 999;
  const auto [r, policy] = setup_on_thread(c);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.must_abort());
  const rt::RtStep* aff = find_step(r, "cpu_affinity");
  ASSERT_NE(aff, nullptr);
  EXPECT_TRUE(aff->failed());
  for (const char* name : {"mlockall", "malloc_no_trim", "prefault_stack", "prefault_heap", "sched_fifo"}) {
    const rt::RtStep* s = find_step(r, name);
    ASSERT_NE(s, nullptr) << name;
    const bool lock_step = std::string(name) == "mlockall" || std::string(name) == "malloc_no_trim";
    if (kSanitizerBuild && lock_step) {  // rt/setup.cpp: the sanitizers' shadow memory cannot be locked
      EXPECT_TRUE(s->skipped) << name;
      EXPECT_NE(s->detail.find("sanitizer build"), std::string::npos) << name << ": " << s->detail;
      continue;
    }
    EXPECT_FALSE(s->skipped) << name;  // attempted despite the failure
    EXPECT_FALSE(s->detail.empty()) << name;
  }
  EXPECT_TRUE(find_step(r, "dma_latency")->skipped);  // not requested
  EXPECT_TRUE(find_step(r, "prefault_stack")->achieved);
  if (::geteuid() == 0) {  // unprivileged, RLIMIT_MEMLOCK may refuse the locked heap growth
    EXPECT_TRUE(find_step(r, "prefault_heap")->achieved);
    EXPECT_TRUE(find_step(r, "sched_fifo")->achieved);
    EXPECT_EQ(policy, SCHED_FIFO);
    if (!kSanitizerBuild) {
      EXPECT_TRUE(find_step(r, "mlockall")->achieved);
    }
  }
  const auto lines = rt::failure_lines(r);
  ASSERT_FALSE(lines.empty());
  int affinity_lines = 0, failed_steps = 0;
  for (const auto& l : lines) {
    EXPECT_EQ(l.rfind("rt: warning: ", 0), 0u);
    affinity_lines += l.find("cpu_affinity failed") != std::string::npos;
  }
  for (const rt::RtStep& s : r.steps) failed_steps += s.failed();
  EXPECT_EQ(affinity_lines, 1);
  EXPECT_EQ(static_cast<int>(lines.size()), failed_steps);  // one line per failed step
  EXPECT_EQ(rt::report_lines(r).size(), r.steps.size());
}

TEST(RtSetup, EnforceWithAValidConfigSucceedsAsRootOrNamesTheFirstFailure) {
  rt::RtConfig c = gentle(rt::RtMode::Enforce);
  c.cpu = 0;
  const auto [r, policy] = setup_on_thread(c);
  if (r.ok) {
    EXPECT_EQ(policy, SCHED_FIFO);
    for (const rt::RtStep& s : r.steps) EXPECT_TRUE(s.achieved || s.skipped) << s.name;
  } else {
    ASSERT_FALSE(r.error.empty());
    int failed = 0;
    for (const rt::RtStep& s : r.steps) failed += s.failed();
    EXPECT_EQ(failed, 1);  // stopped at the first failure
  }
}

TEST(RtSetup, ModeNamesAndJson) {
  rt::RtMode m{};
  EXPECT_TRUE(rt::parse_mode("enforce", m));
  EXPECT_EQ(m, rt::RtMode::Enforce);
  EXPECT_TRUE(rt::parse_mode("off", m));
  EXPECT_EQ(std::string(rt::mode_name(m)), "off");
  EXPECT_FALSE(rt::parse_mode("Enforce", m));
  rt::RtConfig c;
  c.mode = rt::RtMode::Off;
  const nlohmann::json j = rt::setup_realtime(c);
  EXPECT_EQ(j["mode"], "off");
  EXPECT_EQ(j["ok"], true);
  ASSERT_EQ(j["steps"].size(), 7u);
  EXPECT_EQ(j["steps"][0]["name"], "mlockall");
  EXPECT_EQ(j["steps"][0]["skipped"], true);
}

// cpu_set.hpp: the allowed CPUs are those sched_getaffinity reports; a second CPU is never the
// controller's, a requested one must be allowed, and none is named with the allowed list.
TEST(RtCpuSet, AllowedCpusAreTheAffinityMask) {
  std::string e;
  const std::vector<int> cpus = rt::allowed_cpus(e);
  ASSERT_FALSE(cpus.empty()) << e;
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(::sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(static_cast<int>(cpus.size()), CPU_COUNT(&set));
  for (int c : cpus) EXPECT_TRUE(CPU_ISSET(c, &set)) << c;
}

TEST(RtCpuSet, SecondCpuIsNeverTheControllers) {
  std::string why;
  EXPECT_EQ(rt::second_cpu({0, 1}, 1, -1, why), 0);
  EXPECT_EQ(rt::second_cpu({0, 1, 2, 3}, 1, -1, why), 3);
  EXPECT_EQ(rt::second_cpu({0, 1}, -1, -1, why), 1);  // unpinned controller: two allowed CPUs
  EXPECT_EQ(rt::second_cpu({2, 5}, 5, 2, why), 2);
  EXPECT_EQ(rt::second_cpu({1}, 1, -1, why), -1);
  EXPECT_NE(why.find("no allowed CPU other than the controller's (allowed: 1; controller on cpu 1)"), std::string::npos)
      << why;
  EXPECT_EQ(rt::second_cpu({3}, -1, -1, why), -1);
  EXPECT_NE(why.find("controller not pinned"), std::string::npos) << why;
  EXPECT_EQ(rt::second_cpu({0, 1}, 1, 1, why), -1);
  EXPECT_NE(why.find("cpu 1 is the controller's"), std::string::npos) << why;
  EXPECT_EQ(rt::second_cpu({0, 1}, 1, 4, why), -1);
  EXPECT_NE(why.find("cpu 4 is not allowed (allowed: 0,1)"), std::string::npos) << why;
}

}  // namespace
