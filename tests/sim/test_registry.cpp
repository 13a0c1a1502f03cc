// The robot registry (robots/registry.hpp): each entry is its generated robot's constants and adapter;
// a robot of another size or an unknown name is refused by name; the simulated arm runs the robot it is
// given.
#include <gtest/gtest.h>

#include <iiwa14/dynamics.hpp>
#include <panda/dynamics.hpp>
#include <ur5/dynamics.hpp>
#include <robots/registry.hpp>
#include <sim/robot_sim.hpp>
#include <solver/iiwa_robot.hpp>
#include <stdexcept>

namespace {

// The entry's arm of its joint count is the generated robot's; the other joint counts' are empty.
template <class M>
void expect_entry(const robots::Robot& r) {
  constexpr int N = M::kNq;
  EXPECT_EQ(r.name, M::kName);
  EXPECT_EQ(r.dof, N);
  ASSERT_TRUE(r.has_model());
  const robots::Arm<N>& a = r.arm<N>();
  ASSERT_NE(a.model, nullptr);
  ASSERT_EQ(r.joint_names.size(), static_cast<std::size_t>(N));
  for (std::size_t i = 0; i < r.joint_names.size(); ++i) {
    EXPECT_EQ(r.joint_names[i], M::kJointNames[i]);
    EXPECT_EQ(a.limits.q_lower[i], M::kLowerPositionLimit[i]);
    EXPECT_EQ(a.limits.q_upper[i], M::kUpperPositionLimit[i]);
    EXPECT_EQ(a.limits.v_max[i], M::kVelocityLimit[i]);
    EXPECT_EQ(a.limits.effort[i], M::kEffortLimit[i]);
    EXPECT_EQ(a.armature[i], M::kArmature[i]);
  }
  EXPECT_EQ(r.ee_frame, M::kEeFrameName);
  typename M::VectorQ q = M::VectorQ::Constant(0.3), g, g0;
  a.model->gravity(q, g);
  M::gravity(q, g0);
  EXPECT_EQ(g, g0);
  // The arms of the other joint counts are empty.
  if constexpr (N == 7)
    EXPECT_EQ(r.arm<6>().model, nullptr);
  else
    EXPECT_EQ(r.arm<7>().model, nullptr);
}

std::string error_of(const std::string& name) {
  try {
    robots::get(name);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Registry, EntriesAreTheGeneratedRobots) {
  expect_entry<iiwa14::Model>(robots::get("iiwa14"));
  expect_entry<panda::Model>(robots::get("panda"));
  expect_entry<ur5::Model>(robots::get("ur5"));
  EXPECT_EQ(&robots::iiwa14(), &robots::get("iiwa14"));
  EXPECT_EQ(robots::names(), "iiwa14, panda, ur5");
  // The workspace measure of the task check: the iiwa's shoulder is A2's axis origin at 0.36 m.
  EXPECT_NEAR(robots::iiwa14().shoulder.z(), 0.36, 1e-12);
}

std::string error_of(const std::string& name, int joints) {
  try {
    robots::get(name, joints);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// A program built for one joint count refuses a robot of another, naming both; unknown names are refused.
TEST(Registry, RefusesOtherSizesAndUnknownNames) {
  EXPECT_EQ(&robots::get("ur5", 6), &robots::get("ur5"));
  EXPECT_EQ(&robots::get("panda", 7), &robots::get("panda"));
  EXPECT_NE(error_of("ur5", 7).find("robot 'ur5' has 6 joints; this program is built for 7-joint arms only"),
            std::string::npos)
      << error_of("ur5", 7);
  EXPECT_NE(error_of("iiwa14", 6).find("robot 'iiwa14' has 7 joints; this program is built for 6-joint arms only"),
            std::string::npos);
  EXPECT_NE(error_of("kinova").find("unknown robot 'kinova' (the robots: iiwa14, panda, ur5)"), std::string::npos);
  EXPECT_EQ(robots::find("kinova"), nullptr);
}

TEST(Registry, SimSettingsPerRobot) {
  EXPECT_TRUE(robots::iiwa14().has_plant_preset("iiwa"));
  EXPECT_FALSE(robots::get("panda").has_plant_preset("iiwa"));
  EXPECT_TRUE(robots::get("panda").has_plant_preset("ideal"));
  EXPECT_EQ(robots::iiwa14().sim.braking_damping, 50.0);
}

// The simulated Panda: at rest with gravity compensated it stays at rest; its torque saturates at the
// Panda's effort limits (12 N m on joint 7), not the iiwa's (40 N m).
TEST(Registry, SimulatedArmIsTheRobotItIsGiven) {
  sim::SimConfig c;
  c.robot = &robots::get("panda");
  c.safety.mode = sim::SafetyMode::Off;
  sim::RobotSim s(c);
  EXPECT_EQ(&s.robot(), c.robot);
  sim::VectorQ q0;
  q0 << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  ASSERT_EQ(s.reset(q0, sim::VectorQ::Zero()), sim::SimStatus::Ok);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(s.step(sim::VectorQ::Zero()), sim::SimStatus::Ok);
  EXPECT_LT((s.q() - q0).lpNorm<Eigen::Infinity>(), 1e-9);
  sim::VectorQ tau = sim::VectorQ::Zero();
  tau(6) = 30.0;
  s.step(tau);
  EXPECT_NEAR(s.measurement().tau_motor(6), 12.0, 1e-9);
}
