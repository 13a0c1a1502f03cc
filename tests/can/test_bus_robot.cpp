// The drive bus of another robot end to end on the fake bus: the Panda's seven drives (firmware, rated
// torques its URDF effort limits) around the simulated Panda (sim::DrivePlant), its master configured from
// the robot registry (names, effort limits, node count) through the loop's transport, holding a pose with
// the whole torque on the wire; the transport refusing a bus of another size than the controller's (seven
// or six joints); the UR5's six drives around its six-joint arm through the six-joint transport.
#include <gtest/gtest.h>

#include <can/master.hpp>
#include <cmath>
#include <firmware/drive.hpp>
#include <loop/can_transport.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <robots/registry.hpp>
#include <sim/drive_plant.hpp>

#include "drive_bus.hpp"

using namespace can;

namespace {

constexpr std::int64_t kPeriod = 1'000'000;

// The master's configuration of a robot's bus (N joints), as iiwa-mpc's CAN transport fills it.
template <int N = 7>
loop::CanTransportConfig bus_of(const robots::Robot& r) {
  loop::CanTransportConfig c;
  c.robot = r.name;
  c.drives = r.dof;
  for (std::size_t j = 0; j < static_cast<std::size_t>(r.dof); ++j) {
    c.joint_names[j] = r.joint_names[j];
    c.rated_torque_nm[j] = c.max_torque_nm[j] = r.arm<N>().limits.effort[j];
  }
  c.heartbeat_ms = 20;
  c.heartbeat_timeout_ms = 35;
  return c;
}

// The robot's drives (firmware, rated torques its effort limits) around its simulated arm of N joints.
template <int N>
struct RobotArm : testbus::DriveBus {
  const robots::Robot& robot;
  std::unique_ptr<sim::generic::DrivePlant<N>> plant;

  RobotArm(const robots::Robot& r, const solver::generic::VectorQ<N>& q0) : robot(r) {
    sim::generic::SimConfig<N> sc;
    sc.control_dt = 1e-3;
    sc.robot = &r;
    plant = std::make_unique<sim::generic::DrivePlant<N>>(sc, q0);
    for (int j = 0; j < r.dof; ++j)
      add_drive(j + 1, r.arm<N>().limits.effort[static_cast<std::size_t>(j)], plant->motors()[static_cast<std::size_t>(j)]);
    on_tick = [this] { plant->step(); };
    start_drives();
  }
};

// The robot's drives around its arm (iiwa-drive-sim --robot NAME) through the N-joint controller's
// transport (iiwa-mpc --robot NAME --transport can): started from the registry's names and effort limits,
// holding the pose q0 with the whole torque on the wire (nobody else adds gravity on this bus).
template <int N>
void expect_holds_its_pose_over_the_bus(const robots::Robot& robot, const solver::generic::VectorQ<N>& q0) {
  RobotArm<N> a(robot, q0);
  loop::generic::CanTransport<N> master(bus_of<N>(robot), a.master_port);
  loop::generic::Measurement<N> first, m;
  std::string error;
  ASSERT_TRUE(master.start(0.5, first, error)) << error;
  ASSERT_EQ(master.master().drives(), N);
  for (int j = 0; j < N; ++j) EXPECT_NEAR(first.x.q(j), q0(j), 1e-4);
  a.next_cycle = a.bus.now + kPeriod;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    a.bus.advance(a.next_cycle - a.bus.now);
    ASSERT_EQ(master.receive(a.next_cycle, m), loop::RxStatus::Fresh) << "cycle " << k;
    solver::generic::VectorQ<N> g;
    robot.arm<N>().model->gravity(m.x.q, g);
    master.send(g + 100.0 * (q0 - m.x.q) - 1.5 * m.x.v);
    a.next_cycle += kPeriod;
    if (k > 500)
      for (int j = 0; j < N; ++j) worst = std::max(worst, std::fabs(a.plant->arm().q()(j) - q0(j)));
  }
  EXPECT_LT(worst, 2e-3) << robot.name << " holds its pose with the whole torque over its bus";
  for (auto& d : a.drives) EXPECT_EQ(d->state(), State402::OperationEnabled);
  EXPECT_EQ(master.can_counters().lost, 0u);
  EXPECT_EQ(master.drive(N).lsb, robot.arm<N>().limits.effort[N - 1] / kTorqueFullScale);
  nlohmann::json report;
  master.report(report);
  EXPECT_EQ(report["can"]["robot"], robot.name);
  EXPECT_EQ(report["can"]["node_count"], N);
  EXPECT_EQ(report["drives"].size(), static_cast<std::size_t>(N));
  EXPECT_EQ(report["drives"][N - 1]["joint"], robot.joint_names.back());
}

}  // namespace

TEST(CanBusRobot, ThePandasSevenDrivesHoldItsPoseOverTheBus) {
  sim::VectorQ q0;
  q0 << 0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8;
  expect_holds_its_pose_over_the_bus<7>(robots::get("panda"), q0);
  EXPECT_EQ(robots::get("panda").joint_names.back(), "panda_joint7");
}

TEST(CanBusRobot, TheTransportRefusesABusOfAnotherSizeThanTheController) {
  const robots::Robot& panda = robots::get("panda");
  sim::VectorQ q0 = sim::VectorQ::Zero();
  RobotArm<7> a(panda, q0);
  loop::CanTransportConfig c = bus_of(panda);
  c.robot = "a six-joint arm";
  c.drives = 6;
  loop::CanTransport master(c, a.master_port);
  loop::Measurement first;
  std::string error;
  EXPECT_FALSE(master.start(0.5, first, error));
  EXPECT_NE(error.find("has 6 drives; this controller is built for 7 joints"), std::string::npos) << error;
  EXPECT_TRUE(a.master_port.sent.empty());
  // The six-joint controller's transport on the Panda's seven-node bus.
  loop::generic::CanTransport<6> six(bus_of(panda), a.master_port);
  loop::generic::Measurement<6> first6;
  EXPECT_FALSE(six.start(0.5, first6, error));
  EXPECT_NE(error.find("the drive bus of panda has 7 drives; this controller is built for 6 joints"), std::string::npos) << error;
  EXPECT_TRUE(a.master_port.sent.empty());
}

// The UR5's six drives around its six-joint arm.
TEST(CanBusRobot, TheUr5sSixDrivesHoldItsPoseOverTheBus) {
  solver::generic::VectorQ<6> q0;
  q0 << 0.1, -1.2, 1.4, -1.8, -1.57, 0.3;
  expect_holds_its_pose_over_the_bus<6>(robots::get("ur5"), q0);
  EXPECT_EQ(robots::get("ur5").joint_names.back(), "wrist_3_joint");
}
