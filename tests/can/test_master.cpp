// The CANopen master (can/master.hpp) against seven drive firmwares on the fake bus, without the loop
// (no controller, no transport): start-up, the cyclic exchange with zero torque, a silent drive, the
// end of a run; the per-layout behaviour is in test_can_transport.cpp.
#include <gtest/gtest.h>

#include <can/master.hpp>
#include <firmware/drive.hpp>
#include <firmware/sim_motor.hpp>
#include <memory>
#include <vector>

#include "drive_bus.hpp"

using namespace can;

namespace {

// Seven drives on their own simulated motors, rated 40-46 N m, and the master's configuration for them.
struct Bus : testbus::DriveBus {
  std::vector<firmware::SimMotor> motors = std::vector<firmware::SimMotor>(kNumDrives);
  MasterConfig cfg;

  explicit Bus(Layout layout = Layout::Shared) {
    for (int j = 0; j < kNumDrives; ++j) {
      add_drive(j + 1, 40.0 + j, motors[static_cast<std::size_t>(j)]);
      cfg.rated_torque_nm[static_cast<std::size_t>(j)] = cfg.max_torque_nm[static_cast<std::size_t>(j)] = 40.0 + j;
    }
    cfg.layout = layout;
    cfg.heartbeat_ms = 20;
    cfg.heartbeat_timeout_ms = 35;
    start_drives();
  }
  std::string start(Master& m) { return DriveBus::start(m, 2.0); }
  CycleStatus cycle(Master& m, const JointTorques& tau) {
    BusState s;
    return DriveBus::cycle(m, tau, s);
  }
};

}  // namespace

TEST(Master, BringsUpSevenDrivesAndRunsWithoutTheLoop) {
  for (Layout layout : {Layout::Shared, Layout::PerNode}) {
    Bus b(layout);
    Master m(b.cfg, b.master_port);
    ASSERT_EQ(b.start(m), "");
    for (int k = 0; k < 50; ++k) ASSERT_EQ(b.cycle(m, JointTorques{}), CycleStatus::Fresh) << to_string(layout) << " " << k;
    for (auto& d : b.drives) EXPECT_EQ(d->state(), State402::OperationEnabled) << to_string(layout);
    EXPECT_EQ(m.can_counters().lost, 0u);
    m.stop();  // shutdown with the brakes on, NMT pre-operational
    b.bus.advance(1'000'000);
    for (auto& d : b.drives) {
      EXPECT_TRUE(d->brake_engaged());
      EXPECT_EQ(d->nmt_state(), NmtState::PreOperational);
    }
  }
}

TEST(Master, ASilentDriveStopsTheBusNamingItsNode) {
  Bus b;
  Master m(b.cfg, b.master_port);
  ASSERT_EQ(b.start(m), "");
  for (int k = 0; k < 20; ++k) b.cycle(m, JointTorques{});
  b.drives[5]->set_silent(true);
  int cycles = 0;
  while (!m.stopped() && cycles < 10) {
    b.cycle(m, JointTorques{});
    ++cycles;
  }
  EXPECT_TRUE(m.stopped());
  EXPECT_LE(cycles, m.config().feedback_timeout_cycles + 1);
  EXPECT_EQ(m.stop_event().reason, MasterStop::FeedbackTimeout);
  EXPECT_EQ(m.stop_event().node, 6);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(b.cycle(m, JointTorques{}), CycleStatus::Lost);
  for (int j = 0; j < kNumDrives; ++j)
    if (j != 5) {
      EXPECT_NE(b.drives[static_cast<std::size_t>(j)]->state(), State402::OperationEnabled) << j;
    }
}

// A flood that never ends (a frame always queued) ends neither the drain nor the cycle: each drain reads
// at most kMaxDrainFrames, the receive window is checked between drains, so a cycle returns within its
// window plus one drain's frames.
TEST(Master, AFloodOfFramesCannotHoldTheCycleInTheReceiveLoop) {
  Bus b;
  Master m(b.cfg, b.master_port);
  ASSERT_EQ(b.start(m), "");
  for (int k = 0; k < 5; ++k) ASSERT_EQ(b.cycle(m, JointTorques{}), CycleStatus::Fresh);
  const long frames = 100'000'000;  // 100 s of reads at 1 us each
  b.master_port.flood = frames;
  const std::int64_t window = std::llround(m.config().rx_window * m.config().period_s * 1e9);
  const std::int64_t read = b.master_port.flood_read_ns;
  for (int k = 0; k < 3; ++k) {
    b.bus.advance(b.next_cycle - b.bus.now);
    const std::int64_t deadline = b.next_cycle;
    BusState s;
    m.receive(deadline, s);
    b.next_cycle += 1'000'000;
    // One drain before the SYNC, then drains until the window has passed: at most one more drain's reads
    // (and one clock step of the fake bus) beyond the window.
    EXPECT_LE(b.bus.now, deadline + window + 2 * kMaxDrainFrames * read + b.bus.step_ns) << k;
  }
  EXPECT_GT(b.master_port.flood, frames - 3 * 2'000);
  EXPECT_GE(m.can_counters().unknown_id, 1u);
}
