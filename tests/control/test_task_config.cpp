// Task configuration files: the shipped file loads with the paper's parameters; every kind of bad
// input is rejected with a message naming the key (and nothing is returned).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "control/task_config.hpp"
#include "task/pick_place.hpp"

namespace {

const task::PickPlaceParams& pick_place(const control::TaskConfig& c) {
  return dynamic_cast<const task::PickPlaceTask&>(*c.task).params();
}

std::string default_text() {
  std::ifstream f(IIWA_DEFAULT_TASK);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Replaces the first line starting (after indentation) with `key:` by `replacement` (same indent).
std::string with_line(const std::string& text, const std::string& key, const std::string& replacement) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  bool done = false;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(' ');
    if (!done && b != std::string::npos && line.compare(b, key.size() + 1, key + ":") == 0) {
      if (!replacement.empty()) out << line.substr(0, b) << replacement << "\n";
      done = true;
      continue;
    }
    out << line << "\n";
  }
  EXPECT_TRUE(done) << "no line '" << key << ":' in the default config";
  return out.str();
}

// Parsing must fail with a message containing every fragment.
void expect_error(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    control::parse_task_config(text, "test.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const task::ConfigError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg;
  }
}

TEST(TaskConfig, DefaultFileHasThePapersParameters) {
  const control::TaskConfig c = control::load_task_config(IIWA_DEFAULT_TASK);
  EXPECT_EQ(c.mpc.horizon, 30);
  EXPECT_DOUBLE_EQ(c.mpc.node_dt, 0.03);
  EXPECT_DOUBLE_EQ(pick_place(c).cycle_period, 2.0);
  EXPECT_DOUBLE_EQ(pick_place(c).alpha, 40.0);
  EXPECT_DOUBLE_EQ(pick_place(c).beta, 0.85);
  EXPECT_DOUBLE_EQ(pick_place(c).epsilon, 0.02);
  EXPECT_DOUBLE_EQ(c.mpc.q_weight, 1e-2);
  EXPECT_DOUBLE_EQ(c.mpc.v_weight, 1e-1);
  EXPECT_DOUBLE_EQ(c.mpc.control_weight, 1e-2);
  EXPECT_DOUBLE_EQ(c.mpc.limits_weight, 50.0);
  EXPECT_EQ(c.mpc.max_iterations, 1);
  EXPECT_NEAR((pick_place(c).target_a - pick_place(c).target_b).norm(), 0.3, 1e-12);
  EXPECT_EQ(c.mpc.q_ref, c.initial.q);
  EXPECT_DOUBLE_EQ(c.control_period_s, 1e-3);
  EXPECT_DOUBLE_EQ(c.mpc.control_dt, 1e-3);
  EXPECT_DOUBLE_EQ(c.guard.period_s, 1e-3);
  EXPECT_DOUBLE_EQ(c.guard.hold_damping, 5.0);
  EXPECT_DOUBLE_EQ(c.guard.torque_rate_limit, 2e4);
  // The barrier box of the OCP: the URDF's q limits, 0.9 x its velocity limits (the safety controller
  // stops the arm at the limit itself).
  EXPECT_DOUBLE_EQ(c.mpc.state_upper(1), 2.0944);
  EXPECT_DOUBLE_EQ(c.mpc.state_lower(7), -0.9 * 1.48353);
  EXPECT_DOUBLE_EQ(c.mpc.state_upper(13), 0.9 * 2.35619);
}

TEST(TaskConfig, VelocityBarrierFractionDefaultsToTheLimitAndIsChecked) {
  std::string text = default_text();
  const auto at = text.find("  velocity_barrier_fraction:");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) - at + 1);
  const control::TaskConfig c = control::parse_task_config(text, "t", {});
  EXPECT_DOUBLE_EQ(c.mpc.state_lower(7), -1.48353);
  try {
    control::parse_task_config(default_text(), "t", {"ocp.velocity_barrier_fraction=1.5"});
    ADD_FAILURE() << "a fraction above 1 was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("velocity_barrier_fraction"), std::string::npos) << e.what();
  }
}

TEST(TaskConfig, TheControlPeriodIsOneKey) {
  const control::TaskConfig c = control::parse_task_config(default_text(), "t", {"control_period=0.002"});
  EXPECT_DOUBLE_EQ(c.control_period_s, 0.002);
  EXPECT_DOUBLE_EQ(c.mpc.control_dt, 0.002);
  EXPECT_DOUBLE_EQ(c.guard.period_s, 0.002);
  control::TaskConfig d = c;
  EXPECT_FALSE(control::set_control_period(d, 0.05));  // longer than ocp.node_dt
  EXPECT_DOUBLE_EQ(d.control_period_s, 0.002);
}

TEST(TaskConfig, GuardSection) {
  const control::TaskConfig c = control::parse_task_config(
      default_text(), "t", {"guard.torque_rate_limit=1000", "guard.velocity_factor=1.2"});
  EXPECT_DOUBLE_EQ(c.guard.torque_rate_limit, 1000.0);
  EXPECT_DOUBLE_EQ(c.guard.velocity_factor, 1.2);
  EXPECT_TRUE((c.guard.torque_limit.array() > 1e299).all());  // no tighter limit unless given
  const control::TaskConfig t = control::parse_task_config(
      with_line(default_text(), "torque_rate_limit", "torque_limit: [100, 100, 100, 100, 50, 30, 30]\n  torque_rate_limit: 2.0e4"), "t");
  EXPECT_DOUBLE_EQ(t.guard.torque_limit(4), 50.0);
  expect_error(with_line(default_text(), "velocity_factor", "velocity_factor: 0.5"), {"'guard.velocity_factor'", "[1"});
  expect_error(with_line(default_text(), "min_hold_cycles", "min_hold_cycles: 0"), {"'guard.min_hold_cycles'"});
  expect_error(with_line(default_text(), "hold_damping", "hold_damping: -1"), {"'guard.hold_damping'"});
  expect_error(with_line(default_text(), "position_margin", "position_margin: 0.05\n  typo: 1"), {"'guard.typo'", "unknown"});
}

TEST(TaskConfig, OverridesReplaceExistingKeysOnly) {
  const control::TaskConfig c = control::parse_task_config(
      default_text(), "t", {"ocp.control_weight=1e-4", "ocp.horizon=12", "task.target_a=[0.5, 0.0, 0.9]"});
  EXPECT_DOUBLE_EQ(c.mpc.control_weight, 1e-4);
  EXPECT_EQ(c.mpc.horizon, 12);
  EXPECT_DOUBLE_EQ(pick_place(c).target_a.y(), 0.0);
  EXPECT_THROW(control::parse_task_config(default_text(), "t", {"ocp.horizn=12"}), task::ConfigError);
  EXPECT_THROW(control::parse_task_config(default_text(), "t", {"nosection.x=1"}), task::ConfigError);
  EXPECT_THROW(control::parse_task_config(default_text(), "t", {"ocp.horizon"}), task::ConfigError);
}

TEST(TaskConfig, MissingKeysAreNamed) {
  expect_error(with_line(default_text(), "horizon", ""), {"test.yaml", "'ocp.horizon'", "missing"});
  expect_error(with_line(default_text(), "target_b", ""), {"'task.target_b'", "missing"});
  expect_error(with_line(default_text(), "kd", ""), {"'open_loop.kd'", "missing"});
}

TEST(TaskConfig, WrongTypesAreNamed) {
  expect_error(with_line(default_text(), "horizon", "horizon: thirty"), {"'ocp.horizon'", "integer"});
  expect_error(with_line(default_text(), "horizon", "horizon: 2.5"), {"'ocp.horizon'", "integer"});
  expect_error(with_line(default_text(), "alpha", "alpha: [1, 2]"), {"'task.alpha'", "number"});
  expect_error(with_line(default_text(), "target_a", "target_a: [0.5, 0.1]"), {"'task.target_a'", "3 numbers"});
  expect_error(with_line(default_text(), "target_a", "target_a: [0.5, x, 0.9]"), {"'task.target_a[1]'"});
  try {
    control::parse_task_config(default_text(), "test.yaml", {"task=3"});
    ADD_FAILURE() << "accepted a scalar task section";
  } catch (const task::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'task': must be a mapping"), std::string::npos) << e.what();
  }
}

TEST(TaskConfig, NonFiniteAndOutOfRangeValuesAreNamed) {
  expect_error(with_line(default_text(), "beta", "beta: .nan"), {"'task.beta'", "finite"});
  expect_error(with_line(default_text(), "control_weight", "control_weight: .inf"), {"'ocp.control_weight'"});
  expect_error(with_line(default_text(), "control_weight", "control_weight: -1e-2"), {"'ocp.control_weight'", "[0"});
  expect_error(with_line(default_text(), "limits_weight", "limits_weight: -50"), {"'ocp.limits_weight'"});
  expect_error(with_line(default_text(), "horizon", "horizon: -3"), {"'ocp.horizon'", "-3"});
  expect_error(with_line(default_text(), "horizon", "horizon: 500"), {"'ocp.horizon'", "128"});
  expect_error(with_line(default_text(), "node_dt", "node_dt: 0"), {"'ocp.node_dt'"});
  expect_error(with_line(default_text(), "kp", "kp: [1, 1, 1, -1, 1, 1, 1]"), {"'open_loop.kp[3]'"});
  expect_error(with_line(default_text(), "q", "q: [0.1, 3.0, 0.0, 0.7, -0.5, 1.5, 0.0]"), {"'initial_state.q[1]'", "limits"});
  expect_error(with_line(default_text(), "control_period", "control_period: 0.05"), {"'control_period'", "node_dt"});
}

TEST(TaskConfig, TargetsOutOfReachAreRejected) {
  expect_error(with_line(default_text(), "target_a", "target_a: [2.0, 0.0, 1.0]"), {"'task.target_a'", "out of reach"});
  expect_error(with_line(default_text(), "target_b", "target_b: [0.5, 0.0, -0.2]"), {"'task.target_b'", "below"});
  EXPECT_TRUE(control::target_reachability(Eigen::Vector3d(0.5, 0.15, 0.95)).empty());
}

TEST(TaskConfig, UnknownKeysAndBrokenFilesAreRejected) {
  expect_error(default_text() + "extra_key: 1\n", {"'extra_key'", "unknown"});
  expect_error(with_line(default_text(), "alpha", "alpha: 40\n  alhpa: 3"), {"'task.alhpa'", "unknown"});
  expect_error("", {"empty"});
  expect_error("task: [unclosed", {"YAML"});
  expect_error("- a\n- b\n", {"mapping"});
  EXPECT_THROW(control::load_task_config("/nonexistent/task.yaml"), task::ConfigError);
}

TEST(TaskConfig, PartialRelinearisationNeedsTheLineSearch) {
  expect_error(with_line(default_text(), "relinearise_nodes", "relinearise_nodes: 4"),
               {"'mpc.relinearise_nodes'", "armijo"});
  const auto c = control::parse_task_config(default_text(), "t",
                                            {"mpc.relinearise_nodes=4", "mpc.line_search=armijo"});
  EXPECT_EQ(c.mpc.relinearise_nodes, 4);
  EXPECT_FALSE(c.mpc.full_step);
  EXPECT_TRUE(control::parse_task_config(default_text(), "t").mpc.full_step);
}

// The simulator's sections belong to the programs that simulate (apps/shell/program_task.hpp, tested in
// tests/apps/test_sim_task.cpp); the controller's reader accepts them unread and nothing else.
TEST(TaskConfig, SimulatorSectionsAreLeftToTheirReader) {
  EXPECT_NO_THROW(control::parse_task_config(default_text() + "push:\n  start: 2.5\n  whatever: 1\n", "t"));
  expect_error(default_text() + "simulation:\n  substeps: 3\n", {"'simulation'", "unknown"});
}

}  // namespace

namespace {

// The offset-free MPC's observer: off in the shipped file, its keys read, --set reaches them, an absent
// section is off, and every bad value or unknown key is named.
TEST(TaskConfig, DisturbanceObserverSection) {
  const control::TaskConfig shipped = control::parse_task_config(default_text(), "t");
  EXPECT_FALSE(shipped.mpc.observer.enabled);
  EXPECT_DOUBLE_EQ(shipped.mpc.observer.bandwidth, 20.0);
  EXPECT_EQ(shipped.mpc.observer.delay_ticks, 1);
  const control::TaskConfig on = control::parse_task_config(
      default_text(), "t", {"mpc.disturbance_observer.enabled=true", "mpc.disturbance_observer.bandwidth=5"});
  EXPECT_TRUE(on.mpc.observer.enabled);
  EXPECT_DOUBLE_EQ(on.mpc.observer.bandwidth, 5.0);
  const std::string text = default_text();
  const auto b = text.find("  disturbance_observer:");
  const auto e = text.find("\nopen_loop:");
  ASSERT_NE(b, std::string::npos);
  const control::TaskConfig absent = control::parse_task_config(text.substr(0, b) + text.substr(e + 1), "t");
  EXPECT_FALSE(absent.mpc.observer.enabled);
  expect_error(with_line(text, "enabled", "enabled: maybe"), {"'mpc.disturbance_observer.enabled'", "true"});
  expect_error(with_line(text, "bandwidth", "bandwidth: -20"), {"'mpc.disturbance_observer.bandwidth'"});
  expect_error(with_line(text, "bandwidth", "bandwidth: 0"), {"'mpc.disturbance_observer.bandwidth'"});
  expect_error(with_line(text, "delay_ticks", "delay_ticks: -1"), {"'mpc.disturbance_observer.delay_ticks'"});
  expect_error(with_line(text, "delay_ticks", "delay_ticks: 9"), {"'mpc.disturbance_observer.delay_ticks'", "8"});
  expect_error(with_line(text, "max_torque", "max_torque: [1, 1, 1, -1, 1, 1, 1]"),
               {"'mpc.disturbance_observer.max_torque[3]'"});
  expect_error(with_line(text, "bandwidth", "bandwidth: 20\n    gain: 3"), {"'mpc.disturbance_observer.gain'", "unknown"});
  EXPECT_THROW(control::parse_task_config(text, "t", {"mpc.disturbance_observer.gain=3"}), task::ConfigError);
}

}  // namespace

// --- a task names its robot: a program running another robot refuses it naming the file and the key

std::string file_text(const char* path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
std::string panda_text() { return file_text(PANDA_TASK); }
std::string ur5_text() { return file_text(UR5_TASK); }

// The same for the 6-joint reader.
void expect_ur5_error_for(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    control::generic::parse_task_config<6>(text, "test.yaml", {}, robots::get("ur5"));
    ADD_FAILURE() << "accepted for ur5";
  } catch (const task::ConfigError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg;
  }
}

void expect_error_for(const std::string& text, const robots::Robot& robot, std::initializer_list<const char*> fragments) {
  try {
    control::parse_task_config(text, "test.yaml", {}, robot);
    ADD_FAILURE() << "accepted for " << robot.name;
  } catch (const task::ConfigError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg;
  }
}

TEST(TaskConfig, ThePandaTaskIsThePandas) {
  const robots::Robot& panda = robots::get("panda");
  const control::TaskConfig c = control::parse_task_config(panda_text(), "panda.yaml", {}, panda);
  EXPECT_EQ(c.robot, &panda);
  // The limits box is the Panda's: joint 4's upper limit -0.0698 rad, joint 7's velocity 2.61 rad/s x 0.9.
  EXPECT_EQ(c.mpc.state_upper(3), panda.arm<7>().limits.q_upper[3]);
  EXPECT_DOUBLE_EQ(c.mpc.state_upper(7 + 6), 0.9 * panda.arm<7>().limits.v_max[6]);
  EXPECT_EQ(control::parse_task_config(default_text(), "iiwa.yaml").robot, &robots::iiwa14());
}

TEST(TaskConfig, ATaskForAnotherRobotIsRefused) {
  const robots::Robot& panda = robots::get("panda");
  expect_error_for(default_text(), panda, {"test.yaml: key 'robot'", "the task is for iiwa14, the program runs panda"});
  expect_error_for(panda_text(), robots::iiwa14(), {"test.yaml: key 'robot'", "the task is for panda, the program runs iiwa14"});
  // The default robot is the iiwa 14: a file without the key is the iiwa's.
  expect_error_for(with_line(default_text(), "robot", ""), panda, {"key 'robot'", "the task is for iiwa14"});
  expect_error_for(with_line(default_text(), "robot", "robot: kinova"), robots::iiwa14(), {"key 'robot'", "must be one of"});
}

TEST(TaskConfig, JointNamesAndCountMustBeTheRobots) {
  const robots::Robot& panda = robots::get("panda");
  expect_error_for(with_line(panda_text(), "joint_names", "joint_names: [panda_joint1, panda_joint2, panda_joint3]"), panda,
                   {"key 'joint_names'", "3 joints, panda has 7"});
  expect_error_for(with_line(panda_text(), "joint_names",
                             "joint_names: [panda_joint1, panda_joint2, panda_joint3, A4, panda_joint5, panda_joint6, "
                             "panda_joint7]"),
                   panda, {"key 'joint_names[3]'", "'A4', panda's joint 3 is 'panda_joint4'"});
  expect_error_for(with_line(panda_text(), "joint_names", "joint_names: 3"), panda, {"key 'joint_names'", "list of names"});
  // Another DoF: a six-joint start state.
  expect_error_for(with_line(panda_text(), "q", "q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571]"), panda,
                   {"'initial_state.q'", "7"});
  // The Panda's targets lie in its workspace; the iiwa's do not.
  expect_error_for(with_line(default_text(), "robot", "robot: panda"), panda, {"'task.target_a'", "out of reach"});
}

// The UR5's task (robot/tasks/ur5_pick_place.yaml) is read by the 6-joint reader: its limits box is the
// UR5's. A task of another robot, or with another joint count or other joint names, is refused naming the
// file and the key; the iiwa's reader refuses the UR5's file (its robot key).
TEST(TaskConfig, TheUr5TaskIsTheUr5s) {
  const robots::Robot& ur5 = robots::get("ur5");
  const control::generic::TaskConfig<6> c = control::generic::parse_task_config<6>(ur5_text(), "ur5.yaml", {}, ur5);
  EXPECT_EQ(c.robot, &ur5);
  EXPECT_EQ(c.mpc.state_upper(2), ur5.arm<6>().limits.q_upper[2]);  // the elbow: pi
  EXPECT_DOUBLE_EQ(c.mpc.state_upper(6 + 5), 0.9 * ur5.arm<6>().limits.v_max[5]);
  EXPECT_EQ(c.initial.q.size(), 6);
  expect_error_for(ur5_text(), robots::iiwa14(), {"test.yaml: key 'robot'", "the task is for ur5, the program runs iiwa14"});
  expect_ur5_error_for(panda_text(), {"test.yaml: key 'robot'", "the task is for panda, the program runs ur5"});
  expect_ur5_error_for(default_text(), {"test.yaml: key 'robot'", "the task is for iiwa14, the program runs ur5"});
  expect_ur5_error_for(with_line(ur5_text(), "joint_names",
                                 "joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, "
                                 "wrist_2_joint, wrist_3_joint, wrist_4_joint]"),
                       {"test.yaml: key 'joint_names'", "7 joints, ur5 has 6"});
  expect_ur5_error_for(with_line(ur5_text(), "joint_names",
                                 "joint_names: [shoulder_pan_joint, shoulder_lift_joint, A3, wrist_1_joint, "
                                 "wrist_2_joint, wrist_3_joint]"),
                       {"key 'joint_names[2]'", "'A3', ur5's joint 2 is 'elbow_joint'"});
  expect_ur5_error_for(with_line(ur5_text(), "q", "q: [0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0, 0.0]"),
                       {"test.yaml", "'initial_state.q'", "6"});
  expect_ur5_error_for(with_line(ur5_text(), "kp", "kp: [300.0, 300.0, 200.0, 20.0, 20.0]"), {"'open_loop.kp'", "6"});
  // The iiwa's targets are out of the UR5's reach.
  expect_ur5_error_for(with_line(default_text(), "robot", "robot: ur5"), {"'task.target_a'", "out of reach"});
}

