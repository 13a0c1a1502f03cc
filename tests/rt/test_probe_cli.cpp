// iiwa-rt-probe as a program: out-of-range options exit 2 with a message naming the option; a
// short run (mode off, so it works without privileges) writes the JSON keys the comparison
// script reads and a cyclictest-format histogram that iiwa-rt-hist reads back.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "run_command.hpp"

namespace {

using testing_support::run_command;

TEST(ProbeCli, RejectsOutOfRangeOptions) {
  const struct {
    const char* args;
    const char* mentions;
  } cases[] = {
      {"--priority 100", "--priority"},   {"--priority 0", "--priority"},    {"--cpu 999", "--cpu"},
      {"--cpu -2", "--cpu"},              {"--cycles 0", "--cycles"},       {"--period-us 10", "--period-us"},
      {"--busy-us -1", "--busy-us"},      {"--rt maybe", "--rt"}, {"--hist-bins 0", "--hist-bins"},
      {"--cycles abc", "--cycles"},       {"--no-such-option", "no-such-option"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(std::string(RT_PROBE_EXE) + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.mentions), std::string::npos) << c.args << "\n" << r.output;
  }
}

TEST(ProbeCli, ShortRunWritesJsonAndHistogram) {
  const auto dir = testing_support::fresh_dir("probe");
  const std::string json_path = (dir / "p.json").string(), hist = (dir / "h.txt").string(),
                    csv = (dir / "c.csv").string();
  const auto r = run_command(std::string(RT_PROBE_EXE) + " --rt off --cycles 100 --busy-us 20 --hist-bins 500 --json " +
                             json_path + " --histogram " + hist + " --csv " + csv);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(json_path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["cycles"], 100);
  for (const char* k : {"deadline_misses", "wakeup_us", "compute_us", "page_faults", "context_switches", "rt"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"p50", "p99", "p999", "p9999", "max", "min", "avg"}) EXPECT_TRUE(j["wakeup_us"].contains(k)) << k;
  EXPECT_GE(j["wakeup_us"]["min"].get<double>(), 0.0);
  EXPECT_GE(j["compute_us"]["min"].get<double>(), 20.0);
  EXPECT_TRUE(j["page_faults"].contains("minor"));
  EXPECT_EQ(j["rt"]["mode"], "off");
  EXPECT_EQ(j["log"]["written"], 100);

  const auto h = run_command(std::string(RT_HIST_EXE) + " " + hist);
  ASSERT_EQ(h.exit_code, 0) << h.output;
  const nlohmann::json hj = nlohmann::json::parse(h.output);
  EXPECT_EQ(hj["count"], 100);
  EXPECT_EQ(hj["bins"], 500);
}

TEST(ProbeCli, HistToolRejectsAFileThatIsNotAHistogram) {
  const auto dir = testing_support::fresh_dir("hist");
  testing_support::write_text(dir / "bad.txt", "hello\n");
  const auto r = run_command(std::string(RT_HIST_EXE) + " " + (dir / "bad.txt").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("Histogram"), std::string::npos) << r.output;
}

}  // namespace

namespace {

// compare_cyclictest.sh says which tool is missing: run it with a PATH holding only the basic
// commands it needs (no cyclictest, no stress-ng).
TEST(CompareScript, ReportsMissingCyclictestAndStressNg) {
  const auto dir = testing_support::fresh_dir("nopath");
  for (const char* tool : {"nproc", "dirname", "basename", "id", "uname", "grep", "cat"}) {
    const auto r = run_command(std::string("ln -s \"$(command -v ") + tool + ")\" " + (dir / tool).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto r = run_command("PATH=" + dir.string() + " /bin/bash " RT_COMPARE_SCRIPT " --cycles 10");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("cyclictest not found"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("stress-ng not found"), std::string::npos) << r.output;
}

TEST(CompareScript, RejectsBadOptions) {
  for (const char* args : {"--prio 100", "--cpu 999", "--cycles x", "--bogus"}) {
    const auto r = run_command(std::string("/bin/bash " RT_COMPARE_SCRIPT " ") + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  }
}

}  // namespace
