// iiwa-sim as the reviewers run it: the JSON summary's keys and values, and bad input (options,
// config files) rejected with a message naming the problem, exit 2, nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../support/run_command.hpp"

namespace {

using testing_support::run_command;

nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

TEST(IiwaSimCli, ClosedLoopSummaryHasTheReviewedKeys) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-json");
  const auto json = dir / "cl.json";
  const auto r = run_command(std::string(IIWA_SIM_EXE) + " --controller cl --duration 2.1 --quiet --json " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(json);
  for (const char* k : {"controller", "duration_s", "ticks", "horizon", "running_cost", "arrivals", "tracking_error_mean",
                        "velocity_saturation", "solve_us", "status"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["controller"], "cl");
  EXPECT_EQ(j["ticks"], 2100);
  EXPECT_EQ(j["horizon"], 30);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["arrivals"].size(), 2u);
  EXPECT_EQ(j["arrivals"][1]["target"], "b");
  EXPECT_LT(j["arrivals"][1]["ee_error_mm"].get<double>(), 5.0);
  for (const char* k : {"median", "p99", "p999", "max"}) EXPECT_GT(j["solve_us"][k].get<double>(), 0.0) << k;
  EXPECT_GT(j["running_cost"].get<double>(), 0.0);
}

// A second task file whose task is of another kind (robot/tasks/reach.yaml: reach and hold) runs with
// the same programs, nothing in solver/ or control/ knowing the kind: the summary names it, and the end
// effector holds the target within 1 mm at every checkpoint after the first second.
// --robot panda runs the Panda's task: the summary names the robot and its velocity limits.
TEST(IiwaSimCli, ThePandaRunsWithItsTask) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-panda");
  const auto json = dir / "panda.json";
  const auto r = run_command(std::string(IIWA_SIM_EXE) + " --robot panda --config " + PANDA_TASK +
                             " --duration 1.1 --quiet --json " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream f(json);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["robot"], "panda");
  EXPECT_EQ(j["velocity_limits"][6].get<double>(), 2.61);
  EXPECT_EQ(j["status"], "ok");
}

// --robot ur5 runs the UR5's task with the 6-joint closed loop: the summary names the robot, its six
// velocity limits, the arrivals within 5 mm; the CSV log has six joints' columns.
TEST(IiwaSimCli, TheUr5RunsWithItsTask) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-ur5");
  const auto json = dir / "ur5.json", csv = dir / "ur5.csv";
  const auto r = run_command(std::string(IIWA_SIM_EXE) + " --robot ur5 --config " + UR5_TASK +
                             " --duration 2.1 --quiet --json " + json.string() + " --csv " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(json);
  EXPECT_EQ(j["robot"], "ur5");
  ASSERT_EQ(j["velocity_limits"].size(), 6u);
  EXPECT_EQ(j["velocity_limits"][5].get<double>(), 3.2);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["arrivals"].size(), 2u);
  EXPECT_LT(j["arrivals"][1]["ee_error_mm"].get<double>(), 5.0);
  std::ifstream f(csv);
  std::string header;
  std::getline(f, header);
  EXPECT_NE(header.find(",q6,v1,"), std::string::npos) << header;
  EXPECT_EQ(header.find("q7"), std::string::npos) << header;
  EXPECT_NE(header.find(",tau_applied6,ee_x"), std::string::npos) << header;
}

TEST(IiwaSimCli, TheReachTaskFileRuns) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-reach");
  const auto json = dir / "reach.json";
  const auto r = run_command(std::string(IIWA_SIM_EXE) + " --config " + IIWA_REACH_TASK + " --duration 3 --quiet --json " +
                             json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(json);
  EXPECT_EQ(j["task"], "reach");
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["arrivals"].size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) EXPECT_LT(j["arrivals"][i]["ee_error_mm"].get<double>(), 1.0) << i;
}

TEST(IiwaSimCli, OptionsAndOverridesReachTheRun) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-opts");
  const auto json = dir / "ol.json";
  const auto r = run_command(std::string(IIWA_SIM_EXE) + " --controller ol --duration 0.5 --horizon 12 --iterations 2 " +
                             "--seed 7 --set ocp.control_weight=1e-3 --quiet --json " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = read_json(json);
  EXPECT_EQ(j["controller"], "ol");
  EXPECT_EQ(j["horizon"], 12);
  EXPECT_EQ(j["iterations"], 2);
  EXPECT_GT(j["tracking_error_mean"].get<double>(), 0.0);
}

// The simulated robot's safety controller in iiwa-sim: N = 2 (the horizon sweep's short end) drives a joint
// past its velocity limit within the first second. Observed by default (counted, the run goes on), enforced
// with --safety-stop (the arm is stopped: status safety_stop, exit 1, the stop named).
TEST(IiwaSimCli, TheSimulatedRobotObservesOrEnforcesItsLimits) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-safety");
  const std::string base = std::string(IIWA_SIM_EXE) + " --controller cl --horizon 2 --duration 1.5 --quiet --json ";
  const auto r = run_command(base + (dir / "observe.json").string());
  const auto j = read_json(dir / "observe.json");
  EXPECT_NE(j["status"], "safety_stop") << r.output;
  const auto& s = j["safety"];
  EXPECT_EQ(s["mode"], "observe");
  EXPECT_FALSE(s["stopped"].get<bool>());
  EXPECT_EQ(s["stops"], 0);
  ASSERT_GE(s["violations"].get<int>(), 1);
  EXPECT_EQ(s["first_violation"]["limit_kind"], "velocity");
  EXPECT_GT(s["first_violation"]["ratio"].get<double>(), 1.0);

  const auto e = run_command(base + (dir / "enforce.json").string() + " --safety-stop");
  EXPECT_EQ(e.exit_code, 1) << e.output;
  const auto k = read_json(dir / "enforce.json");
  EXPECT_EQ(k["status"], "safety_stop");
  EXPECT_EQ(k["safety"]["mode"], "enforce");
  EXPECT_TRUE(k["safety"]["stopped"].get<bool>());
  EXPECT_EQ(k["safety"]["stops"], 1);
  EXPECT_EQ(k["safety"]["stop"], s["first_violation"]);  // the same first violation, now the stop
  EXPECT_FALSE(k["safety"]["brakes_closed_t"].is_null());  // braked to standstill within the run
}

struct BadCase {
  std::string args;
  std::string expected;  // fragment of the message
};

TEST(IiwaSimCli, BadInputExits2NamingTheProblemAndWritesNothing) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-bad");
  std::ifstream in(IIWA_DEFAULT_TASK);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto missing = dir / "missing.yaml";
  {
    std::string t = text;
    t.erase(t.find("  horizon: 30"), std::string("  horizon: 30").size());
    testing_support::write_text(missing, t);
  }
  const auto nan = dir / "nan.yaml";
  {
    std::string t = text;
    t.replace(t.find("alpha: 40.0"), std::string("alpha: 40.0").size(), "alpha: .nan");
    testing_support::write_text(nan, t);
  }
  const auto far = dir / "far.yaml";
  {
    std::string t = text;
    t.replace(t.find("target_b: [0.50, 0.15, 0.95]"), std::string("target_b: [0.50, 0.15, 0.95]").size(),
              "target_b: [1.50, 0.15, 0.95]");
    testing_support::write_text(far, t);
  }
  const std::vector<BadCase> cases = {
      {"--controller pid", "--controller"},
      {"--duration -1", "--duration"},
      {"--horizon 0", "--horizon"},
      {"--horizon 500", "--horizon"},
      {"--iterations 0", "--iterations"},
      {"--config /nonexistent.yaml", "--config: File does not exist: /nonexistent.yaml"},
      {"--config " + missing.string(), "'ocp.horizon': missing"},
      {"--config " + nan.string(), "'task.alpha': must be finite"},
      {"--config " + far.string(), "'task.target_b': out of reach"},
      {"--set ocp.horizn=3", "no key 'ocp.horizn'"},
      {"--set ocp.control_weight=-1", "'ocp.control_weight'"},
      // --robot: the robot must be known and have a model, and the task must be for it.
      {"--robot kinova", "--robot: kinova not in {iiwa14,panda,ur5}"},
      {"--robot ur5", "built-in pick_place.yaml: key 'robot': the task is for iiwa14, the program runs ur5"},
      {"--robot ur5 --config " + std::string(PANDA_TASK), "panda_pick_place.yaml: key 'robot': the task is for panda, the program runs ur5"},
      {"--config " + std::string(UR5_TASK), "ur5_pick_place.yaml: key 'robot': the task is for ur5, the program runs iiwa14"},
      {"--robot ur5 --config " + std::string(UR5_TASK) + " --plant iiwa", "key 'plant.preset': 'iiwa' is not a preset of ur5"},
      {"--robot panda", "built-in pick_place.yaml: key 'robot': the task is for iiwa14, the program runs panda"},
      {"--config " + std::string(PANDA_TASK), "panda_pick_place.yaml: key 'robot': the task is for panda, the program runs iiwa14"},
      {"--robot panda --config " + std::string(PANDA_TASK) + " --plant iiwa", "key 'plant.preset': 'iiwa' is not a preset of panda"},
  };
  for (const auto& c : cases) {
    const auto json = dir / "out.json";
    const auto r = run_command(std::string(IIWA_SIM_EXE) + " " + c.args + " --quiet --json " + json.string());
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(json)) << c.args;
  }
}

}  // namespace

namespace {

// --plant picks the simulated arm; the summary names it with its seed and values; one effect changes with
// --set plant.KEY=VALUE; bad plant input exits 2 naming the key; an unstable plant ends `failed`, no NaN.
TEST(IiwaSimCli, PlantPresetsReachTheRunAndTheSummary) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-plant");
  const auto json = dir / "iiwa.json";
  auto r = run_command(std::string(IIWA_SIM_EXE) + " --controller cl --duration 0.3 --plant iiwa --seed 5 --quiet --json " +
                       json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = read_json(json);
  EXPECT_EQ(j["plant"]["preset"], "iiwa");
  EXPECT_EQ(j["plant"]["seed"], 5);
  EXPECT_DOUBLE_EQ(j["plant"]["friction_coulomb"][0].get<double>(), 0.336);
  EXPECT_EQ(j["plant"]["delay_ticks"], 1);
  r = run_command(std::string(IIWA_SIM_EXE) + " --controller cl --duration 0.3 --quiet --set plant.friction_viscous=[1,1,1,1,1,1,1] --json " +
                  json.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = read_json(json);
  EXPECT_EQ(j["plant"]["preset"], "ideal");
  EXPECT_DOUBLE_EQ(j["plant"]["friction_viscous"][6].get<double>(), 1.0);
  for (const char* bad : {"--plant franka", "--set plant.torque_noise=-1", "--set plant.delay_ticks=31", "--set plant.frition=1"}) {
    r = run_command(std::string(IIWA_SIM_EXE) + " --controller cl --duration 0.1 --quiet " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.output;
  }
  EXPECT_NE(r.output.find("plant.frition"), std::string::npos) << r.output;
}

TEST(IiwaSimCli, AnUnstablePlantEndsTheRunFailedWithTheReason) {
  const auto dir = testing_support::fresh_dir("iiwa-sim-unstable");
  const auto json = dir / "u.json";
  // Links a tenth of the URDF's and no rotor inertia: the robot's gravity compensation throws the arm up.
  const auto r = run_command(std::string(IIWA_SIM_EXE) + " --controller cl --duration 1 --quiet --set plant.link_inertia_scale=0.1 " +
                             "--set plant.armature=[0,0,0,0,0,0,0] --json " + json.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream f(json);
  std::stringstream text;
  text << f.rdbuf();
  EXPECT_EQ(text.str().find("NaN"), std::string::npos);
  const auto j = nlohmann::json::parse(text.str());
  EXPECT_EQ(j["status"], "failed");
  EXPECT_NE(j["error"].get<std::string>().find("the plant went unstable"), std::string::npos) << j["error"];
  EXPECT_TRUE(j["running_cost"].is_number());
  EXPECT_LT(j["ticks"].get<long>(), 1000);
}

}  // namespace
