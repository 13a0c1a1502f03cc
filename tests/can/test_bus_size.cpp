// The drive bus sized by the robot: a bus of N nodes (N = the robot's joint count; the UR5's six, the
// Panda's seven, from their generated constants) brought up and run by the master against N firmware
// drives on the fake bus; a missing and an extra node refused naming them; a node count the shared
// command frame cannot hold refused; the bus budget for six and seven drives.
#include <gtest/gtest.h>

#include <can/bus_budget.hpp>
#include <can/master.hpp>
#include <cmath>
#include <cstdio>
#include <firmware/drive.hpp>
#include <firmware/sim_motor.hpp>
#include <memory>
#include <panda/dynamics.hpp>
#include <ur5/dynamics.hpp>
#include <vector>

#include "drive_bus.hpp"

using namespace can;

namespace {

constexpr std::int64_t kPeriod = 1'000'000;

// A robot's joints as the bus needs them: names and URDF effort limits (the drives' rated torque 0x6076).
struct Joints {
  std::string robot;
  std::vector<std::string> names;
  std::vector<double> effort;
};
template <class M>
Joints joints_of(const char* robot) {
  Joints j{robot, {}, {}};
  for (std::string_view n : M::kJointNames) j.names.emplace_back(n);
  for (double e : M::kEffortLimit) j.effort.push_back(e);
  return j;
}

// `on_bus` firmware drives (nodes 1..on_bus, rated torques from `bus`) and a master configured for `robot`.
struct SizedBus : testbus::DriveBus {
  std::vector<firmware::SimMotor> motors;
  MasterConfig cfg;

  SizedBus(const Joints& robot, const Joints& bus_joints, int on_bus, Layout layout = Layout::Shared)
      : motors(static_cast<std::size_t>(on_bus)) {
    for (int j = 0; j < on_bus; ++j) {
      motors[static_cast<std::size_t>(j)].set_position(0.1 * (j + 1));
      add_drive(j + 1, bus_joints.effort[static_cast<std::size_t>(j) % bus_joints.effort.size()],
                motors[static_cast<std::size_t>(j)]);
    }
    cfg.robot = robot.robot;
    cfg.drives = static_cast<int>(robot.names.size());
    for (std::size_t j = 0; j < robot.names.size(); ++j) {
      cfg.joint_names[j] = robot.names[j];
      cfg.rated_torque_nm[j] = cfg.max_torque_nm[j] = robot.effort[j];
    }
    cfg.layout = layout;
    cfg.heartbeat_ms = 20;
    cfg.heartbeat_timeout_ms = 35;
    start_drives();
  }
  std::string start(Master& m) { return DriveBus::start(m, 0.5); }
  int requests_to(int node) const {  // SDO requests the master sent to this node
    int k = 0;
    for (const Frame& f : master_port.sent) k += f.id == kIdSdoRxBase + static_cast<std::uint32_t>(node);
    return k;
  }
};

// N drives started and run: every node configured by SDO (and no other), N feedback frames per SYNC, each
// drive's torque the commanded one to within half a step, each joint's position the drive's encoder.
void start_and_exchange(const Joints& robot, Layout layout) {
  const int n = static_cast<int>(robot.names.size());
  SizedBus b(robot, robot, n, layout);
  Master m(b.cfg, b.master_port);
  ASSERT_EQ(b.start(m), "");
  EXPECT_EQ(m.drives(), n);
  for (int node = 1; node <= n; ++node) EXPECT_GT(b.requests_to(node), 20) << robot.robot << " node " << node;
  EXPECT_EQ(b.requests_to(n + 1), 0) << "the start-up walks exactly the robot's nodes";
  JointTorques tau{};
  for (int j = 0; j < n; ++j) tau[static_cast<std::size_t>(j)] = 0.01 * robot.effort[static_cast<std::size_t>(j)] * (j % 2 ? -1 : 1) * (j + 1);
  BusState s;
  const std::size_t wire_before = b.bus.wire.size();
  for (int k = 0; k < 50; ++k) ASSERT_EQ(b.cycle(m, tau, s), CycleStatus::Fresh) << robot.robot << " cycle " << k;
  b.bus.advance(100'000);  // the last command reaches the drives
  for (int j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    EXPECT_EQ(b.drives[i]->state(), State402::OperationEnabled) << robot.robot << " " << robot.names[i];
    EXPECT_NEAR(b.motors[i].torque(), tau[i], 0.5 * torque_lsb(robot.effort[i]) + 1e-12) << robot.names[i];
    EXPECT_NEAR(s.q[i], 0.1 * (j + 1), kRadPerCount) << robot.names[i];
  }
  int feedback = 0, commands = 0, command_len_seen = 0;
  for (std::size_t k = wire_before; k < b.bus.wire.size(); ++k) {
    const Frame& f = b.bus.wire[k];
    feedback += node_of(f.id, kIdTpdo1Base) != 0;
    if (f.id == kIdCommand) {
      ++commands;
      command_len_seen = f.len;
    }
  }
  EXPECT_EQ(feedback, 50 * n);
  if (layout == Layout::Shared) {
    EXPECT_EQ(commands, 50);
    EXPECT_EQ(command_len_seen, command_len(n));
  }
  EXPECT_EQ(m.can_counters().lost + m.can_counters().malformed + m.can_counters().unknown_node, 0u);
  m.stop();
  b.bus.advance(kPeriod);
  for (auto& d : b.drives) EXPECT_TRUE(d->brake_engaged());
}

}  // namespace

TEST(BusSize, SixAndSevenNodeBusesStartAndExchangeWithTheFirmware) {
  const Joints ur5 = joints_of<ur5::Model>("ur5"), panda = joints_of<panda::Model>("panda");
  ASSERT_EQ(ur5.names.size(), 6u);
  ASSERT_EQ(panda.names.size(), 7u);
  for (Layout layout : {Layout::Shared, Layout::PerNode}) {
    start_and_exchange(ur5, layout);
    start_and_exchange(panda, layout);
  }
}

TEST(BusSize, ADriveMissingFromTheRobotsBusIsNamed) {
  const Joints panda = joints_of<panda::Model>("panda");
  SizedBus b(panda, panda, 6);  // the Panda's master, a six-drive bus
  Master m(b.cfg, b.master_port);
  const std::string e = b.start(m);
  EXPECT_NE(e.find("joint panda_joint7 (node 7)"), std::string::npos) << e;
  EXPECT_NE(e.find("heard nodes 1-6"), std::string::npos) << e;
  EXPECT_NE(e.find("7 drives"), std::string::npos) << e;
  EXPECT_FALSE(m.may_command());
  std::printf("missing: %s\n", e.c_str());
}

TEST(BusSize, ANodeTheRobotDoesNotHaveIsRefusedNamingIt) {
  const Joints ur5 = joints_of<ur5::Model>("ur5"), panda = joints_of<panda::Model>("panda");
  SizedBus b(ur5, panda, 7);  // the UR5's master, the Panda's seven drives on the bus
  Master m(b.cfg, b.master_port);
  const std::string e = b.start(m);
  EXPECT_NE(e.find("node 7 is on"), std::string::npos) << e;
  EXPECT_NE(e.find("ur5 has 6 joints, nodes 1-6"), std::string::npos) << e;
  for (int node = 1; node <= 7; ++node) EXPECT_EQ(b.requests_to(node), 0) << "refused before any SDO, node " << node;
  std::printf("extra: %s\n", e.c_str());
}

TEST(BusSize, ACountTheSharedCommandFrameCannotHoldIsRefused) {
  MasterConfig c;
  c.robot = "big";
  for (std::size_t j = 0; j < c.joint_names.size(); ++j) {
    char name[8];
    std::snprintf(name, sizeof name, "J%zu", j + 1);
    c.joint_names[j] = name;
    c.rated_torque_nm[j] = c.max_torque_nm[j] = 10.0;
  }
  std::string e;
  c.drives = kMaxSharedDrives;
  EXPECT_TRUE(check_config(c, e)) << e;
  c.drives = kMaxSharedDrives + 1;  // 56 bytes would fit a 64-byte frame, but 17 mapping entries do not fit 16
  EXPECT_FALSE(check_config(c, e));
  EXPECT_NE(e.find("cannot hold 13 drives"), std::string::npos) << e;
  EXPECT_NE(e.find("17 mapping entries"), std::string::npos) << e;
  EXPECT_NE(e.find("at most 12"), std::string::npos) << e;
  c.layout = Layout::PerNode;  // one command frame per drive: any count up to the capacity
  EXPECT_TRUE(check_config(c, e)) << e;
  for (int bad : {0, kMaxDrives + 1}) {
    c.drives = bad;
    EXPECT_FALSE(check_config(c, e)) << bad;
    EXPECT_NE(e.find("must be 1..16"), std::string::npos) << e;
  }
  c.layout = Layout::Shared;
  c.drives = 6;
  c.rated_torque_nm[5] = NAN;
  EXPECT_FALSE(check_config(c, e));
  EXPECT_NE(e.find("joint J6 (node 6)"), std::string::npos) << e;
  // The master refuses such a bus before it sends anything.
  testbus::FakeBus bus;
  testbus::FakePort port{bus};
  c.rated_torque_nm[5] = 10.0;
  c.drives = 13;
  Master m(c, port);
  BusState first;
  EXPECT_FALSE(m.start(0.1, first, e));
  EXPECT_NE(e.find("cannot hold 13 drives"), std::string::npos) << e;
  EXPECT_TRUE(port.sent.empty());
}

TEST(BusSize, TheSharedFrameAndItsMappingForEachCount) {
  EXPECT_EQ(command_len(7), 32);
  EXPECT_EQ(command_len(6), 32);  // 28 bytes mapped, padded to the next CAN FD length
  EXPECT_EQ(command_len(1), 8);   // a classic frame
  EXPECT_EQ(command_len(12), 64);
  EXPECT_EQ(command_len(15), 64);
  EXPECT_EQ(command_len(16), 0);  // 68 bytes: no CAN FD frame
  EXPECT_TRUE(shared_layout_holds(12));
  EXPECT_FALSE(shared_layout_holds(13));
  for (int n = 1; n <= kMaxSharedDrives; ++n)
    for (int node = 1; node <= n; ++node) {
      const PdoConfig p = shared_command_rpdo(node, n);
      EXPECT_EQ(mapped_bytes(p), command_mapped_len(n)) << n << " " << node;
      EXPECT_LE(p.count, kMaxPdoEntries);
      // node's slot: controlword then target torque at byte 4 + 4 (node - 1)
      int bits = 0, e = 0;
      while (map_object(p.entry[e]) != kObjControlword) bits += map_bits(p.entry[e++]);
      EXPECT_EQ(bits / 8, kCommandSlotOffset + kCommandSlotLen * (node - 1));
      EXPECT_EQ(map_object(p.entry[e + 1]), kObjTargetTorque);
    }
  CommandPdo c;
  for (int n = 0; n < 6; ++n) c.slot[n] = {static_cast<std::uint16_t>(0x0F + n), static_cast<std::int16_t>(100 * n)};
  const Frame f = encode_command(c, 6);
  EXPECT_EQ(f.len, 32);
  EXPECT_TRUE(f.fd);
  for (int node = 1; node <= 6; ++node) EXPECT_EQ(decode_command_slot(f, node).target_torque, 100 * (node - 1));
  for (int i = command_mapped_len(6); i < 32; ++i) EXPECT_EQ(f.data[i], 0) << "padding byte " << i;
}

TEST(BusSize, TheBudgetForSixAndSevenDrives) {
  // Seven: the figures of can/README.md (unchanged); six: one feedback frame less, the same 32-byte command.
  EXPECT_NEAR(1e6 * cycle_bus_time_s(7), 573.625, 1e-9);
  EXPECT_NEAR(1e6 * cycle_bus_time_s(6), 573.625 - 52.25, 1e-9);
  EXPECT_DOUBLE_EQ(cycle_bus_time_s(), cycle_bus_time_s(7));
  EXPECT_NEAR(100 * cycle_bus_load_with_emcy(1e-3, 7), 70.8625, 1e-9);
  EXPECT_NEAR(100 * cycle_bus_load_with_emcy(1e-3, 6), 65.6375, 1e-9);
  const auto l7 = layouts(7), l6 = layouts(6);
  EXPECT_NEAR(1e6 * layout_bus_time_s(l7[1]), 1230.75, 1e-9);
  EXPECT_NEAR(1e6 * layout_bus_time_s(l6[1]), 65 + 6 * 52.25 + 6 * 105 + 65, 1e-9);
  EXPECT_NEAR(1e6 * layout_bus_time_s(l7[2]), 2405.0, 1e-9);
  EXPECT_NEAR(1e6 * layout_bus_time_s(l6[2]), 65 + 6 * 95 + 12 * 115 + 65, 1e-9);
  EXPECT_NEAR(1e6 * classic_cycle_bus_time_s(1e6, 7), 2695.0, 1e-9);
  EXPECT_NEAR(1e6 * classic_cycle_bus_time_s(1e6, 6), 2 * 65 + (12 + 4) * 135 + 135, 1e-9);
  EXPECT_LE(cycle_bus_load(1e-3, 6), kMaxBusLoad);
  std::printf("1 kHz: 7 drives %.1f us = %.1f %%, 6 drives %.1f us = %.1f %% (limit %.0f %%)\n", 1e6 * cycle_bus_time_s(7),
              100 * cycle_bus_load(1e-3, 7), 1e6 * cycle_bus_time_s(6), 100 * cycle_bus_load(1e-3, 6), 100 * kMaxBusLoad);
  // The heartbeats: one SYNC slot per node modulo 8, so two can share a period beyond eight drives.
  EXPECT_EQ(cycle_frames(8)[3].per_cycle, 1);
  EXPECT_EQ(cycle_frames(9)[3].per_cycle, 2);
  EXPECT_EQ(cycle_frames(6)[1].per_cycle, 6);
}
