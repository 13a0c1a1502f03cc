// The problem-file reader and the iiwa-ocp program: every field read, malformed or inconsistent files
// rejected with a message naming the problem and the key (exit status 2), output matching the reference.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>
#include <sys/wait.h>

#include "solver/problem_json.hpp"

using namespace solver;
using nlohmann::json;

namespace {

json reference() {
  std::ifstream in(IIWA_REFERENCE_FILE);
  return json::parse(in);
}

// A file with only the first reference problem, modified by `edit`.
std::string variant(const std::function<void(json&)>& edit) {
  json f = reference();
  json p = f["problems"][0];
  edit(p);
  f["problems"] = json::array({p});
  return f.dump();
}

void expect_error(const std::string& text, std::initializer_list<const char*> fragments) {
  const ProblemFile pf = parse_problem_text(text);
  ASSERT_FALSE(pf.ok());
  EXPECT_TRUE(pf.problems.empty());
  for (const char* f : fragments) EXPECT_NE(pf.error.find(f), std::string::npos) << "'" << f << "' not in: " << pf.error;
}

struct RunResult {
  int status;
  std::string out;
};
RunResult run(const std::string& args) {
  const std::string cmd = std::string(IIWA_OCP_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string write_temp(const std::string& text) {
  char name[] = "/tmp/iiwa_ocp_test_XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  FILE* f = fdopen(fd, "w");
  std::fputs(text.c_str(), f);
  std::fclose(f);
  return name;
}

// Text that is not JSON: an object that never closes.
const std::string kNotJson = "{not json";

}  // namespace

TEST(ProblemJson, ReadsTheReferenceFile) {
  const ProblemFile pf = read_problem_file(IIWA_REFERENCE_FILE);
  ASSERT_TRUE(pf.ok()) << pf.error;
  ASSERT_EQ(pf.problems.size(), 3u);
  const ProblemSpec& s = pf.problems[2];
  EXPECT_EQ(s.name, "reach-n30-gravq-vel");
  EXPECT_EQ(s.problem->N, 30);
  EXPECT_EQ(s.problem->dt, 0.03);
  EXPECT_EQ(s.options.max_iterations, 500);
  EXPECT_EQ(s.options.stop_threshold, 1e-9);
  EXPECT_EQ(s.problem->node(0).control_ref, ControlReference::GravityQ);
  EXPECT_EQ(s.problem->node(0).ee_velocity_weight, 0.02);
  EXPECT_EQ(s.problem->node(30).ee_velocity_weight, 2.0);
  EXPECT_EQ(s.problem->node(30).control_weight, 0.0);
  EXPECT_EQ(s.problem->node(30).ee_position_weight, 100.0);
  EXPECT_EQ(s.problem->node(5).limits_upper(8), 1.48353);
  EXPECT_EQ(pf.problems[0].problem->node(0).control_ref, ControlReference::GravityQ0);
  EXPECT_FALSE(s.problem->has_torque_limits);
  EXPECT_EQ(s.reference_solve_us, 14433.843499999999);  // expected.solve_us_median (Crocoddyl)
}

TEST(ProblemJson, PerNodeWeightsTorqueLimitsAndReferences) {
  const ProblemFile pf = parse_problem_text(variant([](json& p) {
    p["per_node"] = json::array();
    for (int k = 0; k <= 30; ++k) p["per_node"].push_back(json::object());
    p["per_node"][3] = {{"ee_position_weight", 7.5}, {"ee_position_target", {0.1, 0.2, 0.3}}, {"ee_velocity_weight", 0.4}};
    p["per_node"][30] = {{"ee_position_weight", 0.0}};
    p["torque_limits"] = {{"lower", {-1, -2, -3, -4, -5, -6, -7}}, {"upper", {1, 2, 3, 4, 5, 6, 7}}};
    p["running"]["control_reg"]["reference"] = {1, 2, 3, 4, 5, 6, 7};
  }));
  ASSERT_TRUE(pf.ok()) << pf.error;
  const OcpProblem& pr = *pf.problems[0].problem;
  EXPECT_EQ(pr.node(3).ee_position_weight, 7.5);
  EXPECT_EQ(pr.node(3).ee_position_target, Vector3(0.1, 0.2, 0.3));
  EXPECT_EQ(pr.node(3).ee_velocity_weight, 0.4);
  EXPECT_EQ(pr.node(4).ee_position_weight, 1.0);
  EXPECT_EQ(pr.node(4).ee_position_target, Vector3(0.45, 0.15, 1.0));
  EXPECT_EQ(pr.node(30).ee_position_weight, 0.0);
  EXPECT_TRUE(pr.has_torque_limits);
  EXPECT_EQ(pr.u_lower(6), -7.0);
  EXPECT_EQ(pr.node(0).control_ref, ControlReference::Constant);
  EXPECT_EQ(pr.node(0).control_ref_value(2), 3.0);
  const ProblemFile z = parse_problem_text(variant([](json& p) { p["running"]["control_reg"]["reference"] = "zero"; }));
  ASSERT_TRUE(z.ok());
  EXPECT_EQ(z.problems[0].problem->node(0).control_ref_value, VectorU::Zero());
}

TEST(ProblemJson, MalformedTopLevelSaysWhy) {
  expect_error(kNotJson, {"invalid JSON"});
  expect_error("[1,2]", {"problems"});
  expect_error(R"({"problems": 3})", {"problems"});
  expect_error(R"({"format": "other/2", "problems": []})", {"format"});
}

TEST(ProblemJson, BadHorizonAndStepNameTheProblemAndTheKey) {
  expect_error(variant([](json& p) { p.erase("dt"); }), {"reach-n30", "'dt'", "missing"});
  expect_error(variant([](json& p) { p["dt"] = "fast"; }), {"reach-n30", "'dt'", "number"});
  expect_error(variant([](json& p) { p["dt"] = -0.01; }), {"reach-n30", "'dt'"});
  expect_error(variant([](json& p) { p["dt"] = 0; }), {"reach-n30", "'dt'"});
  expect_error(variant([](json& p) { p["N"] = 0; }), {"reach-n30", "'N'"});
  expect_error(variant([](json& p) { p["N"] = 1000; }), {"reach-n30", "'N'"});
  expect_error(variant([](json& p) { p["N"] = 2.5; }), {"reach-n30", "'N'", "integer"});
}

TEST(ProblemJson, BadInitialStateNamesTheProblemAndTheKey) {
  expect_error(variant([](json& p) { p["x0"]["q"] = {1, 2, 3}; }), {"reach-n30", "'x0.q'", "7"});
  expect_error(variant([](json& p) { p["x0"]["v"][2] = "x"; }), {"reach-n30", "'x0.v[2]'"});
}

TEST(ProblemJson, BadCostTermsNameTheKey) {
  expect_error(variant([](json& p) { p["running"]["ee_position"].erase("target"); }),
               {"reach-n30", "'running.ee_position.target'", "missing"});
  expect_error(variant([](json& p) { p["running"]["ee_position"]["weight"] = -1; }),
               {"'running.ee_position.weight'"});
  expect_error(variant([](json& p) { p["running"]["ee_position"]["wieght"] = 1; }),
               {"'running.ee_position.wieght'", "unknown"});
  expect_error(variant([](json& p) { p["terminal"]["state_reg"]["v_weights"] = {1, 2}; }),
               {"'terminal.state_reg.v_weights'"});
  expect_error(variant([](json& p) { p["running"]["control_reg"]["reference"] = "gravity"; }),
               {"'running.control_reg.reference'"});
  expect_error(variant([](json& p) { p["terminal"]["control_reg"] = {{"weight", 1}, {"reference", "zero"}}; }),
               {"'terminal.control_reg'", "terminal"});
  expect_error(variant([](json& p) { p["running"]["state_limits"]["lower"][3] = 5.0; }),
               {"'running.state_limits.lower[3]'", "upper"});
}

TEST(ProblemJson, BadPerNodeCostsAndTorqueLimitsNameTheKey) {
  expect_error(variant([](json& p) { p["per_node"] = json::array({json::object()}); }), {"'per_node'", "31"});
  expect_error(variant([](json& p) {
                 p["per_node"] = json::array();
                 for (int k = 0; k <= 30; ++k) p["per_node"].push_back(json::object());
                 p["per_node"][7]["ee_velocity_weight"] = "high";
               }),
               {"'per_node[7].ee_velocity_weight'"});
  expect_error(variant([](json& p) { p["torque_limits"] = {{"lower", {0, 0, 0, 0, 0, 0, 0}}, {"upper", {1, 1, 1, -1, 1, 1, 1}}}; }),
               {"'torque_limits.lower[3]'"});
  expect_error(variant([](json& p) { p["torque_limits"] = {{"lower", {0, 0, 0, 0, 0, 0, 0}}}; }),
               {"'torque_limits.upper'", "missing"});
}

TEST(ProblemJson, BadSolverOptionsAndProblemKeysNameTheKey) {
  expect_error(variant([](json& p) { p["solver"]["stop_threshold"] = 0; }), {"'solver.stop_threshold'"});
  expect_error(variant([](json& p) { p["solver"]["initial_guess"] = "zero"; }), {"'solver.initial_guess'"});
  expect_error(variant([](json& p) { p["solver"].erase("max_iterations"); }), {"'solver.max_iterations'"});
  expect_error(variant([](json& p) { p["name"] = 12; }), {"'name'"});
  expect_error(variant([](json& p) { p["bogus"] = 12; }), {"reach-n30", "'bogus'", "unknown"});
}

// A duplicate name, and an error in a problem after the first: the message names that problem.
TEST(ProblemJson, ErrorsInLaterProblemsNameThatProblem) {
  json f = reference();
  f["problems"][1]["name"] = "reach-n30";
  expect_error(f.dump(), {"reach-n30", "duplicate"});
  f = reference();
  f["problems"][2]["running"]["state_reg"]["q_ref"] = 1.0;
  expect_error(f.dump(), {"reach-n30-gravq-vel", "'running.state_reg.q_ref'"});
}

TEST(IiwaOcp, SolvesTheReferenceFile) {
  const RunResult r = run(std::string("--problem ") + IIWA_REFERENCE_FILE);
  ASSERT_EQ(r.status, 0) << r.out;
  const json ref = reference();
  std::istringstream lines(r.out);
  std::string line;
  std::size_t i = 0;
  while (std::getline(lines, line)) {
    ASSERT_LT(i, 3u) << line;
    const json o = json::parse(line);
    const json& e = ref["problems"][i]["expected"];
    EXPECT_EQ(o["name"], ref["problems"][i]["name"]);
    EXPECT_EQ(o["converged"], e["converged"]);
    EXPECT_EQ(o["iterations"], e["iterations"]);
    EXPECT_NEAR(o["cost"].get<double>(), e["cost"].get<double>(), 1e-6 * e["cost"].get<double>());
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(o["ee_final"][j].get<double>(), e["ee_final"][j].get<double>(), 1e-4);
    for (int j = 0; j < 7; ++j) EXPECT_NEAR(o["us_0"][j].get<double>(), e["us_0"][j].get<double>(), 1e-4);
    EXPECT_TRUE(o["stop"].is_number());
    EXPECT_GT(o["solve_us"].get<double>(), 0.0);
    ++i;
  }
  EXPECT_EQ(i, 3u);
}

TEST(IiwaOcp, RepeatTimesColdSolvesAndReportsThePhases) {
  const RunResult r = run(std::string("--repeat 3 --problem ") + IIWA_REFERENCE_FILE);
  ASSERT_EQ(r.status, 0) << r.out;
  const json ref = reference();
  std::vector<json> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  ASSERT_EQ(lines.size(), 3u) << r.out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json& o = lines[i];
    const json& e = ref["problems"][i]["expected"];
    SCOPED_TRACE(o["name"].get<std::string>());
    EXPECT_EQ(o["repeat"], 3);
    EXPECT_EQ(o["iterations"], e["iterations"]);  // every repetition is the same cold solve
    const double med = o["solve_us"].get<double>(), mn = o["solve_us_min"].get<double>();
    EXPECT_GT(mn, 0.0);
    EXPECT_LE(mn, med);
    EXPECT_GT(o["solve_cpu_us"].get<double>(), 0.0);
    EXPECT_LE(o["solve_cpu_us_min"].get<double>(), o["solve_cpu_us"].get<double>());
    const json& ph = o["phases_us"];
    const double phases = ph["derivatives"].get<double>() + ph["backward"].get<double>() + ph["forward"].get<double>();
    EXPECT_GT(ph["derivatives"].get<double>(), 0.0);
    EXPECT_GT(ph["backward"].get<double>(), 0.0);
    EXPECT_GT(ph["forward"].get<double>(), 0.0);
    EXPECT_LT(phases, 1.5 * o["solve_us"].get<double>());  // phase medians vs the solve median
    EXPECT_EQ(o["backward_passes"].get<int>(), e["iterations"].get<int>() + 1);
    EXPECT_GE(o["forward_passes"].get<int>(), o["backward_passes"].get<int>());
    EXPECT_EQ(o["crocoddyl_solve_us"].get<double>(), e["solve_us_median"].get<double>());
    EXPECT_NEAR(o["speedup"].get<double>(), e["solve_us_median"].get<double>() / med, 1e-9 * o["speedup"].get<double>());
  }
  EXPECT_EQ(run("--repeat 0 --problem " + std::string(IIWA_REFERENCE_FILE)).status, 2);
}

TEST(IiwaOcp, BadFilesExitWithStatus2AndAMessage) {
  const std::string bad = write_temp(variant([](json& p) { p["running"]["state_reg"]["q_weights"] = {1, 2, 3}; }));
  RunResult r = run("--problem " + bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("reach-n30"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("running.state_reg.q_weights"), std::string::npos) << r.out;
  std::remove(bad.c_str());
  const std::string trunc = write_temp("{\"problems\": [");
  r = run("--problem " + trunc);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("invalid JSON"), std::string::npos) << r.out;
  std::remove(trunc.c_str());
  r = run("--problem /nonexistent/file.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos);
  r = run("");
  EXPECT_EQ(r.status, 2);
}
