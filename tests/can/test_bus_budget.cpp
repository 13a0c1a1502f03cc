// The bus-load budget (can/bus_budget.hpp) from the header's frame definitions: a layout change that
// overflows the bus fails here.
#include <gtest/gtest.h>

#include <can/bus_budget.hpp>
#include <cstdio>

using namespace can;

TEST(BusBudget, ClassicFrameLengthsMatchTheKnownWorstCase) {
  // 8 data bytes, 11-bit id: 111 bits unstuffed + 24 stuff bits worst case = 135 (Davis et al. 2007).
  EXPECT_EQ(classic_frame_bits(8).nominal, 135);
  EXPECT_EQ(classic_frame_bits(0).nominal, 55);
}

TEST(BusBudget, FdFrameLengths) {
  // 1 byte: 33 nominal; ESI+DLC 5, data 8, 3 more stuff bits, stuff count 4, CRC17 + 6 fixed stuff, delimiter.
  EXPECT_EQ(fd_frame_bits(1).nominal, 33);
  EXPECT_EQ(fd_frame_bits(1).data, 5 + 8 + 3 + 4 + 23 + 1);
  EXPECT_EQ(fd_frame_bits(32).data, 5 + 256 + 65 + 4 + 28 + 1);  // CRC21 above 16 bytes
  const FrameBits no_brs = fd_frame_bits(12, false);
  EXPECT_EQ(no_brs.data, 0);
  EXPECT_EQ(no_brs.nominal, fd_frame_bits(12).nominal + fd_frame_bits(12).data);
  EXPECT_TRUE(valid_fd_length(kFeedbackLen));
  EXPECT_TRUE(valid_fd_length(kCommandLen));
}

TEST(BusBudget, TheCycleFitsSixtyPercentOfOneMillisecond) {
  const double load = cycle_bus_load(1e-3);
  std::printf("1 kHz, 7 drives, %.0f/%.0f Mbit/s: %.1f us per period = %.1f %% (limit %.0f %%)\n",
              kBusRates.nominal_bps / 1e6, kBusRates.data_bps / 1e6, 1e6 * cycle_bus_time_s(), 100 * load,
              100 * kMaxBusLoad);
  EXPECT_LE(load, kMaxBusLoad);
  // Every frame type the cycle sends is in the budget, with its real length and format (CiA 301 services
  // of at most 8 bytes classic, the PDOs CAN FD).
  int per_cycle = 0;
  for (const CycleFrame& f : kCycleFrames) {
    per_cycle += f.per_cycle;
    EXPECT_EQ(f.fd, f.len > kMaxClassicLen) << f.name;
  }
  EXPECT_EQ(per_cycle, 1 + kNumDrives + 1 + 1);
  // A period that also carries an EMCY (an event: a fault, then the quick stop) still fits the period.
  std::printf("a period with one EMCY (classic, 8 bytes): %.1f %%\n", 100 * cycle_bus_load_with_emcy(1e-3));
  EXPECT_LT(cycle_bus_load_with_emcy(1e-3), 1.0);
  EXPECT_NEAR(cycle_bus_load_with_emcy(1e-3) - load, classic_frame_bits(8).nominal * 1e-6 / 1e-3, 1e-9);
}

// The firmware's heartbeat rule (firmware/src/drive.cpp): in the SYNC slots, one per period per 8 drives,
// while the heartbeat time (20 ms here) is at least 8 periods; else each drive's whenever it is due.
TEST(BusBudget, HeartbeatsInTheirSlotsOrEveryDrivesInOnePeriod) {
  EXPECT_EQ(heartbeats_per_period(7, 1e-3, 20), 1);
  EXPECT_EQ(heartbeats_per_period(9, 1e-3, 20), 2);
  EXPECT_EQ(heartbeats_per_period(6, 2.5e-3, 20), 1);  // exactly 8 periods
  EXPECT_EQ(heartbeats_per_period(6, 4e-3, 20), 6);
  EXPECT_EQ(heartbeats_per_period(6, 10e-3, 20), 6);
  EXPECT_EQ(heartbeats_per_period(7, 50e-3, 20), 21);  // three per drive in a 50 ms period
  EXPECT_EQ(heartbeats_per_period(7, 1e-3, 0), 0);     // heartbeats off
  EXPECT_DOUBLE_EQ(bus_load_budget(1e-3, kNumDrives, 20), cycle_bus_load(1e-3));
  const double heartbeat_s = frame_time_s(classic_frame_bits(kHeartbeatLen));
  EXPECT_NEAR(bus_load_budget(10e-3, 6, 20) - cycle_bus_load(10e-3, 6), 5 * heartbeat_s / 10e-3, 1e-12);
  EXPECT_NEAR(bus_load_budget(1e-3, 6, 0) - cycle_bus_load(1e-3, 6), -heartbeat_s / 1e-3, 1e-12);
}

TEST(BusBudget, ClassicCanAndSlowerDataRatesDoNotFit) {
  const double classic = classic_cycle_bus_time_s() / 1e-3;
  std::printf("classic CAN 1 Mbit/s: %.1f %%; CAN FD 1/5 Mbit/s: %.1f %%; 1/2 Mbit/s: %.1f %%\n", 100 * classic,
              100 * cycle_bus_load(1e-3, {1e6, 5e6}), 100 * cycle_bus_load(1e-3, {1e6, 2e6}));
  EXPECT_GT(classic, 1.0);                                   // more than the whole period
  EXPECT_GT(cycle_bus_load(1e-3, {1e6, 5e6}), kMaxBusLoad);  // why the data phase runs at 8 Mbit/s
}

TEST(BusBudget, EveryLayoutTheMasterCanChooseAndWhichFitAtOneKilohertz) {
  for (const LayoutBudget& l : kLayouts)
    std::printf("layout %-8s %7.1f us per period = %5.1f %% at 1 kHz; within %.0f %% up to %.0f Hz\n", l.name,
                1e6 * layout_bus_time_s(l), 100 * layout_bus_time_s(l) / 1e-3, 100 * kMaxBusLoad, layout_max_rate_hz(l));
  EXPECT_DOUBLE_EQ(layout_bus_time_s(kLayouts[0]), cycle_bus_time_s());  // the shared layout is the budget's
  EXPECT_LE(layout_bus_time_s(kLayouts[0]) / 1e-3, kMaxBusLoad);         // the one that fits at 1 kHz
  EXPECT_GT(layout_bus_time_s(kLayouts[1]) / 1e-3, 1.0);                 // per-node commands: more than the period
  EXPECT_GT(layout_bus_time_s(kLayouts[2]) / 1e-3, 1.0);                 // CiA 402 fixed mappings: likewise
  EXPECT_NEAR(1e6 * layout_bus_time_s(kLayouts[1]), 65 + 7 * 52.25 + 7 * 105 + 65, 1e-6);
  EXPECT_NEAR(1e6 * layout_bus_time_s(kLayouts[2]), 65 + 7 * 95 + 14 * 115 + 65, 1e-6);
}
