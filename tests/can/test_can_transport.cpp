// The bus master (loop::CanTransport) and seven drive firmware instances (firmware/) around the
// simulated arm (iiwa-drive-sim's DrivePlant) on the in-process fake bus: start-up, the cyclic exchange,
// counters on both sides, and every fault reaction (silent drive, EMCY, dead controller, start-up
// faults, SDO aborts, bad frames, bus-off, non-finite commands); and the product's closed loop over the
// bus, for the iiwa's seven drives and the UR5's six (the fixture is generic over the joint count).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <can/bus_budget.hpp>
#include <cmath>
#include <iiwa14/dynamics.hpp>
#include <sim/drive_plant.hpp>
#include <firmware/drive.hpp>
#include <loop/can_transport.hpp>
#include <safety/command_guard.hpp>
#include <control/controller_factory.hpp>
#include <solver/iiwa_robot.hpp>
#include <loop/control_loop.hpp>
#include <memory>
#include <shell/program_task.hpp>
#include <task/arrivals.hpp>
#include <robots/registry.hpp>
#include <nlohmann/json.hpp>

#include "drive_bus.hpp"

using namespace can;
using testbus::FakeBus;
using testbus::FakePort;

namespace {

constexpr std::int64_t kPeriod = 1'000'000;

// `robot`'s drives (N joints; the iiwa 14's seven by default) around its simulated arm on the fake bus.
template <int N>
struct BusArm : testbus::DriveBus {
  using VectorQ = solver::generic::VectorQ<N>;
  const robots::Robot& robot;
  std::unique_ptr<sim::generic::DrivePlant<N>> plant;
  std::unique_ptr<loop::generic::CanTransport<N>> master;
  loop::CanTransportConfig cfg;
  VectorQ q0 = VectorQ::Zero();
  int hold_back = -1;        // this drive (index) handles no frame before hold_until (a slow drive)
  int sdo_mute = -1;         // this drive (index) never sees an SDO request (its answers never come)
  std::int64_t hold_until = 0;

  const std::array<double, N>& effort() const { return robot.arm<N>().limits.effort; }

  // `period_ns`: the drives' tick, the arm's step and the control period.
  explicit BusArm(int num_drives = N, double rated_scale_joint3 = 1.0, const VectorQ* start = nullptr,
                  std::int64_t period_ns = kPeriod, const robots::Robot& r = robots::iiwa14())
      : robot(r) {
    if constexpr (N == 7) q0 << 0.1, 0.5, -0.2, -1.2, 0.1, 0.8, 0.0;
    if (start != nullptr) q0 = *start;
    period = period_ns;
    sim::generic::SimConfig<N> sc;
    sc.control_dt = 1e-9 * static_cast<double>(period);
    sc.robot = &r;
    cfg.period_s = sc.control_dt;
    plant = std::make_unique<sim::generic::DrivePlant<N>>(sc, q0);
    for (int j = 0; j < num_drives; ++j)
      add_drive(j + 1, effort()[static_cast<std::size_t>(j)] * (j == 2 ? rated_scale_joint3 : 1.0),
                plant->motors()[static_cast<std::size_t>(j)]);
    cfg.robot = r.name;
    cfg.drives = N;
    for (std::size_t j = 0; j < N; ++j) {
      cfg.joint_names[j] = r.joint_names[j];
      cfg.rated_torque_nm[j] = effort()[j];
      cfg.max_torque_nm[j] = effort()[j];
    }
    cfg.heartbeat_ms = 20;
    cfg.heartbeat_timeout_ms = 35;
    handles_frames = [this](std::size_t j, std::int64_t now) {
      if (static_cast<int>(j) == sdo_mute)
        std::erase_if(ports[j]->rx, [j](const Frame& f) { return f.id == kIdSdoRxBase + j + 1; });
      return static_cast<int>(j) != hold_back || now >= hold_until;
    };
    on_tick = [this] { plant->step(); };
    start_drives();
  }
  void make_master() { master = std::make_unique<loop::generic::CanTransport<N>>(cfg, master_port); }
  bool start(std::string& error, loop::generic::Measurement<N>& first) {
    if (!master) make_master();
    const bool ok = master->start(2.0, first, error);
    next_cycle = bus.now + period;
    return ok;
  }
  // Gravity plus a stiff joint PD to q0: the whole torque (no robot adds gravity on this bus).
  VectorQ hold(const loop::generic::Measurement<N>& m) const {
    VectorQ g;
    robot.arm<N>().model->gravity(m.x.q, g);
    return g + 400.0 * (q0 - m.x.q) - 40.0 * m.x.v;
  }
  // One control cycle; returns what receive() said.
  loop::RxStatus cycle(const VectorQ* tau = nullptr) {
    bus.advance(next_cycle - bus.now);
    loop::generic::Measurement<N> m;
    const loop::RxStatus s = master->receive(next_cycle, m);
    if (s == loop::RxStatus::Fresh) master->send(tau != nullptr ? *tau : hold(m));
    next_cycle += period;
    return s;
  }
  int count_wire(std::uint32_t id) const {
    int n = 0;
    for (const Frame& f : bus.wire) n += f.id == id && !f.error;
    return n;
  }
};
using Arm = BusArm<7>;

void start_ok(Arm& a) {
  std::string error;
  loop::Measurement first;
  ASSERT_TRUE(a.start(error, first)) << error;
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(first.x.q(j), a.q0(j), 1e-4);
}

}  // namespace

TEST(CanBus, StartsEnablesHoldsAndBothSidesCountTheSame) {
  Arm a;
  start_ok(a);
  EXPECT_TRUE(a.master->may_command());
  for (int k = 0; k < 2000; ++k) ASSERT_EQ(a.cycle(), loop::RxStatus::Fresh) << "cycle " << k;
  a.bus.advance(100'000);  // the last command reaches the drives
  double worst = 0.0;
  for (int j = 0; j < 7; ++j) {
    EXPECT_EQ(a.drives[static_cast<std::size_t>(j)]->state(), State402::OperationEnabled);
    worst = std::max(worst, std::fabs(a.plant->arm().q()(j) - a.q0(j)));
  }
  EXPECT_LT(worst, 2e-3) << "the arm holds its pose with the whole torque over the bus";
  const loop::CanCounters& c = a.master->can_counters();
  EXPECT_EQ(c.lost, 0u);
  EXPECT_EQ(c.late, 0u);
  EXPECT_EQ(c.malformed + c.unknown_id + c.unknown_node + c.error_frames, 0u);
  std::uint64_t tpdo = 0;
  for (auto& d : a.drives) {
    EXPECT_EQ(d->counters().commands, c.commands_sent) << "every command frame reached drive " << int(d->node());
    EXPECT_EQ(d->counters().syncs, c.sync_sent);
    EXPECT_EQ(d->counters().watchdog_trips, 0u);
    EXPECT_EQ(d->counters().late_commands, 0u);
    tpdo += d->counters().tpdo_sent;
  }
  EXPECT_EQ(c.feedback_received, tpdo);
  EXPECT_GT(c.heartbeats_received, 7u * 2000 / 28);
  nlohmann::json j;
  a.master->report(j);
  const double load = j["can"]["bus_load_percent"].get<double>();
  EXPECT_GT(load, 40.0);
  EXPECT_LT(load, 100.0 * cycle_bus_load(1e-3));  // the budget counts a heartbeat in every period
  EXPECT_LT(j["can"]["quantisation"]["worst_percent_of_smallest_effort"].get<double>(), 1.0);
  EXPECT_EQ(j["drives"][3]["state"], "OPERATION_ENABLED");
  // The end of a good run: shutdown, brakes on, no watchdog trips afterwards.
  a.master->stop();
  a.bus.advance(20 * kPeriod);
  for (auto& d : a.drives) {
    EXPECT_EQ(d->state(), State402::ReadyToSwitchOn);
    EXPECT_EQ(d->counters().watchdog_trips, 0u);
    EXPECT_EQ(d->nmt_state(), NmtState::PreOperational);
  }
}

TEST(CanBus, ASilentDriveIsDetectedAndEveryOtherDriveQuickStops) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 300; ++k) a.cycle();
  a.drives[3]->set_silent(true);  // A4 stops answering
  const std::uint64_t silent_at = a.master->can_counters().cycles;
  int k = 0;
  while (!a.master->stopped() && k++ < 100) a.cycle();
  ASSERT_TRUE(a.master->stopped());
  const loop::CanStopEvent& e = a.master->stop_event();
  EXPECT_EQ(e.reason, loop::CanStop::FeedbackTimeout);
  EXPECT_EQ(e.node, 4);
  const double detect_cycles = static_cast<double>(e.cycle - silent_at);
  EXPECT_LE(detect_cycles, a.cfg.feedback_timeout_cycles + 1);
  EXPECT_LE(e.since_last_frame_ms, a.cfg.heartbeat_timeout_ms + 1.0);
  for (int n = 0; n < 5; ++n) EXPECT_EQ(a.cycle(), loop::RxStatus::Lost);
  for (int j = 0; j < 7; ++j) {
    const auto& d = *a.drives[static_cast<std::size_t>(j)];
    EXPECT_EQ(d.counters().quick_stops, 1u) << "drive " << j + 1;
    EXPECT_TRUE(d.state() == State402::QuickStopActive || d.state() == State402::SwitchOnDisabled) << to_string(d.state());
    EXPECT_EQ(d.counters().watchdog_trips, 0u) << "stopped by the master, before any watchdog";
  }
  nlohmann::json j;
  a.master->report(j);
  EXPECT_EQ(j["can"]["stop"]["joint"], "A4");
  EXPECT_EQ(j["can"]["stop"]["reason"], "feedback_timeout");
}

TEST(CanBus, AnEmcyStopsEveryDriveAndNamesTheJoint) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 200; ++k) a.cycle();
  a.drives[1]->raise_fault(kEmcyDriveTemperature, kErrRegTemperature, false);
  a.cycle();
  a.cycle();
  ASSERT_TRUE(a.master->stopped());
  EXPECT_EQ(a.master->stop_event().node, 2);
  EXPECT_TRUE(a.master->stop_event().reason == loop::CanStop::Emcy || a.master->stop_event().reason == loop::CanStop::DriveFault);
  for (int n = 0; n < 3; ++n) a.cycle();
  for (int j = 0; j < 7; ++j) {
    if (j == 1) continue;
    EXPECT_EQ(a.drives[static_cast<std::size_t>(j)]->counters().quick_stops, 1u);
  }
  EXPECT_EQ(a.master->drive(2).last_emcy_code, kEmcyDriveTemperature);
}

TEST(CanBus, WhenTheControllerDiesEveryWatchdogTripsWithinFiveCycles) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 300; ++k) a.cycle();
  const std::size_t wire_before = a.bus.wire.size();
  a.bus.advance(20 * kPeriod);  // no SYNC, no command from here on
  for (int j = 0; j < 7; ++j) {
    const auto& d = *a.drives[static_cast<std::size_t>(j)];
    EXPECT_EQ(d.counters().watchdog_trips, 1u);
    EXPECT_LE(d.last_watchdog().since_command_us, 5'000u) << "drive " << j + 1;
    EXPECT_TRUE(d.state() == State402::FaultReactionActive || d.state() == State402::Fault);
  }
  std::array<bool, 7> emcy{};
  for (std::size_t i = wire_before; i < a.bus.wire.size(); ++i) {
    const int n = node_of(a.bus.wire[i].id, kIdEmcyBase);
    if (valid_node(n) && a.bus.wire[i].len == kEmcyLen) emcy[static_cast<std::size_t>(n - 1)] = true;
  }
  for (int j = 0; j < 7; ++j) EXPECT_TRUE(emcy[static_cast<std::size_t>(j)]) << "EMCY from node " << j + 1;
}

TEST(CanBus, ADriveInAPersistentFaultAtStartUpIsNamed) {
  Arm a;
  a.drives[4]->raise_fault(kEmcyDriveTemperature, kErrRegTemperature, true);
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A5 (node 5) is in FAULT at start-up"), std::string::npos) << error;
  EXPECT_NE(error.find("0x4310"), std::string::npos) << error;
}

TEST(CanBus, ARecoverableFaultAtStartUpIsReset) {
  Arm a;
  a.drives[2]->raise_fault(kEmcyDriveTemperature, kErrRegTemperature, false);
  start_ok(a);
  EXPECT_EQ(a.drives[2]->counters().fault_resets, 1u);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(a.cycle(), loop::RxStatus::Fresh);
}

TEST(CanBus, AMissingDriveIsNamed) {
  Arm a(6);
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A7 (node 7)"), std::string::npos) << error;
}

TEST(CanBus, AWrongDriveAtANodeIsRefused) {
  Arm a(7, 0.5);
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A3 (node 3): rated torque 0x6076"), std::string::npos) << error;
}

TEST(CanBus, AnUnexpectedIdentityIsRefusedNamingNodeObjectAndValues) {
  Arm a;
  a.cfg.product_code.fill(0x00001234);
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A1 (node 1): product code 0x1018:02 is 0x00140402, the bus configuration expects 0x00001234"),
            std::string::npos)
      << error;
}

TEST(CanBus, AnSdoTimeoutIsAbortedAndRetriedABoundedNumberOfTimes) {
  Arm a;
  a.sdo_mute = 3;
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A4 (node 4): SDO read 0x1000:00: no answer within 200 ms, 3 tries (each aborted with "
                       "0x05040000 SDO protocol timed out)"),
            std::string::npos)
      << error;
  int aborts = 0;
  for (const Frame& f : a.bus.wire)
    if (f.id == kIdSdoRxBase + 4 && f.data[0] == kSdoAbort && get_u32(f.data + 4) == kAbortTimeout) ++aborts;
  EXPECT_EQ(aborts, 3);
  EXPECT_EQ(a.master->can_counters().sdo_timeouts, 3u);
  for (auto& d : a.drives) EXPECT_TRUE(d->brake_engaged());
}

TEST(CanBus, ADriveThatRebootsMidRunStopsEveryDrive) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 30; ++k) a.cycle();
  a.drives[2]->start();  // a power glitch: boot-up message while operational
  for (int k = 0; k < 30; ++k) a.cycle();
  EXPECT_TRUE(a.master->stopped());
  EXPECT_EQ(a.master->stop_event().reason, loop::CanStop::DriveRebooted);
  EXPECT_EQ(a.master->stop_event().node, 3);
  for (int j = 0; j < 7; ++j) {
    const State402 s = a.drives[static_cast<std::size_t>(j)]->state();
    EXPECT_TRUE(s == State402::QuickStopActive || s == State402::SwitchOnDisabled) << "A" << j + 1 << " " << to_string(s);
  }
  EXPECT_TRUE(a.drives[2]->brake_engaged());
}

TEST(CanBus, ThePerNodeLayoutStartsEnablesAndHolds) {
  Arm a;
  a.cfg.layout = loop::CanLayout::PerNode;
  start_ok(a);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(a.cycle(), loop::RxStatus::Fresh);
  for (auto& d : a.drives) EXPECT_EQ(d->state(), State402::OperationEnabled);
  EXPECT_EQ(a.count_wire(kIdCommand), 0);  // no shared frame
  for (int n = 1; n <= 7; ++n) {
    EXPECT_GE(a.count_wire(0x200u + n), 100) << n;
    EXPECT_EQ(a.drives[static_cast<std::size_t>(n - 1)]->counters().late_commands, 0u);
  }
  for (const Frame& f : a.bus.wire)
    if (f.id > 0x200 && f.id <= 0x207) {
      EXPECT_FALSE(f.fd);
      EXPECT_EQ(f.len, kNodeCommandLen);
    }
  EXPECT_EQ(a.master->can_counters().lost, 0u);
}

TEST(CanBus, APerNodeIdentityFromTheBusConfigurationIsChecked) {
  Arm a;
  a.cfg.vendor_id[5] = 0x0000ABCD;
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A6 (node 6): vendor ID 0x1018:01 is 0x00000000, the bus configuration expects 0x0000ABCD"),
            std::string::npos)
      << error;
}

TEST(CanBus, DrivesWithOnlyCia402MappingsRunInTheCia402Layout) {
  Arm a;
  for (int j = 0; j < 7; ++j) {  // the iiwa-drive-sim --fixed-mapping variant
    firmware::DriveConfig dc;
    dc.node = static_cast<std::uint8_t>(j + 1);
    dc.rated_torque_nm = iiwa14::kEffortLimit[static_cast<std::size_t>(j)];
    dc.fixed_mapping = true;
    a.drives[static_cast<std::size_t>(j)] =
        std::make_unique<firmware::Drive>(dc, firmware::Hal{*a.ports[static_cast<std::size_t>(j)], a.clock, a.plant->motors()[static_cast<std::size_t>(j)]});
    a.drives[static_cast<std::size_t>(j)]->start();
  }
  a.cfg.layout = loop::CanLayout::Cia402;
  start_ok(a);
  for (int k = 0; k < 200; ++k) ASSERT_EQ(a.cycle(), loop::RxStatus::Fresh) << k;
  for (auto& d : a.drives) EXPECT_EQ(d->state(), State402::OperationEnabled);
  EXPECT_EQ(a.master->can_counters().lost, 0u);
  EXPECT_EQ(a.master->can_counters().malformed, 0u);
  for (int n = 1; n <= 7; ++n) {
    EXPECT_GE(a.count_wire(0x180u + n), 200);
    EXPECT_GE(a.count_wire(0x280u + n), 200);
    EXPECT_GE(a.count_wire(0x200u + n), 200);
  }
  for (const Frame& f : a.bus.wire) EXPECT_FALSE(f.fd) << std::hex << f.id;  // every frame classic
  // The measured state is the arm's: the hold keeps it at q0.
  loop::Measurement m;
  a.bus.advance(a.next_cycle - a.bus.now);
  ASSERT_EQ(a.master->receive(a.next_cycle, m), loop::RxStatus::Fresh);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(m.x.q(j), a.q0(j), 2e-3);
}

TEST(CanBus, OurRemappableDrivesRunInTheCia402LayoutToo) {
  Arm a;  // from their defaults (RPDO1 0x6040, TPDO1 0x6041) the master writes the CiA 402 layout
  a.cfg.layout = loop::CanLayout::Cia402;
  start_ok(a);
  for (int k = 0; k < 100; ++k) ASSERT_EQ(a.cycle(), loop::RxStatus::Fresh) << k;
  for (auto& d : a.drives) EXPECT_EQ(d->state(), State402::OperationEnabled);
  EXPECT_EQ(a.master->can_counters().lost, 0u);
  EXPECT_GE(a.count_wire(0x287), 100);
}

TEST(CanBus, ADriveWithFixedMappingsIsRefusedNamingTheObjectAndAbort) {
  Arm a;
  // A drive that offers only its default mappings (RPDO1 0x6040, TPDO1 0x6041): the layout cannot be
  // written; the start fails at its first mapping write, and nothing was enabled.
  firmware::DriveConfig dc;
  dc.node = 5;
  dc.rated_torque_nm = iiwa14::kEffortLimit[4];
  dc.fixed_mapping = true;
  a.drives[4] = std::make_unique<firmware::Drive>(dc, firmware::Hal{*a.ports[4], a.clock, a.plant->motors()[4]});
  a.drives[4]->start();
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A5 (node 5): SDO write 0x1600:00 aborted: 0x06010002 attempt to write a read only object"),
            std::string::npos)
      << error;
  for (auto& d : a.drives) {
    EXPECT_TRUE(d->brake_engaged());
    EXPECT_NE(d->state(), State402::OperationEnabled);
  }
}

TEST(CanBus, AnSdoAbortIsReportedWithItsCode) {
  Arm a;
  a.cfg.watchdog_cycles = 0;  // out of the drive's range
  std::string error;
  loop::Measurement first;
  EXPECT_FALSE(a.start(error, first));
  EXPECT_NE(error.find("joint A1 (node 1): SDO write 0x2000:00 aborted: 0x06090030 invalid value"), std::string::npos)
      << error;
}

TEST(CanBus, MalformedUnknownAndForeignFramesAreCountedAndIgnored) {
  Arm a;
  FakePort cansend(a.bus);
  start_ok(a);
  for (int k = 0; k < 50; ++k) a.cycle();
  Frame f = Frame::classic(0x123, 4);                 // unknown id
  cansend.send(f);
  Frame eff = Frame::classic(0x1234567, 2);           // 29-bit id
  eff.eff = true;
  cansend.send(eff);
  cansend.send(encode_feedback(8, {}));               // node 8 does not exist
  cansend.send(Frame::fd_brs(kIdTpdo1Base + 1, 2));   // feedback of the wrong length
  cansend.send(Frame::classic(kIdEmcyBase + 2, 3));   // EMCY of the wrong length
  Frame hb = encode_heartbeat(3, NmtState::Operational);
  hb.data[0] = 0x42;                                  // no such NMT state
  cansend.send(hb);
  cansend.send(Frame::fd_brs(kIdCommand, 5));         // a short command: the drives count it
  for (int k = 0; k < 50; ++k) ASSERT_EQ(a.cycle(), loop::RxStatus::Fresh);
  const loop::CanCounters& c = a.master->can_counters();
  EXPECT_EQ(c.unknown_id, 2u);
  EXPECT_EQ(c.unknown_node, 1u);
  EXPECT_EQ(c.malformed, 3u);
  EXPECT_EQ(c.foreign, 1u);
  EXPECT_EQ(c.lost, 0u);
  EXPECT_FALSE(a.master->stopped());
  for (auto& d : a.drives) {
    EXPECT_EQ(d->counters().malformed, 1u);
    EXPECT_EQ(d->state(), State402::OperationEnabled);
  }
}

TEST(CanBus, BusOffStopsEveryDrive) {
  Arm a;
  FakePort controller_errors(a.bus);
  start_ok(a);
  for (int k = 0; k < 20; ++k) a.cycle();
  Frame e = Frame::classic(kErrBusOff, 8);
  e.error = true;
  controller_errors.send(e);
  a.cycle();
  ASSERT_TRUE(a.master->stopped());
  EXPECT_EQ(a.master->stop_event().reason, loop::CanStop::BusOff);
  EXPECT_EQ(a.master->can_counters().error_frames, 1u);
  EXPECT_EQ(a.master->can_counters().bus_off, 1u);
}

TEST(CanBus, ANonFiniteTorqueNeverReachesAMotor) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 20; ++k) a.cycle();
  loop::Measurement m;
  a.bus.advance(a.next_cycle - a.bus.now);
  ASSERT_EQ(a.master->receive(a.next_cycle, m), loop::RxStatus::Fresh);
  control::VectorQ tau = a.hold(m);
  tau(2) = NAN;
  a.master->send(tau);
  a.next_cycle += kPeriod;
  a.bus.advance(100'000);
  EXPECT_TRUE(std::isfinite(a.plant->motors()[2].torque()));
  EXPECT_EQ(a.drives[2]->counters().invalid_commands, 1u);
  for (int k = 0; k < 5; ++k) a.cycle();
  EXPECT_EQ(a.drives[2]->state(), State402::OperationEnabled);
}

TEST(CanBus, OneMissingAnswerIsExtrapolatedAndCountedLost) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 10; ++k) a.cycle();
  a.drives[5]->set_silent(true);  // one TPDO never comes
  a.cycle();
  a.drives[5]->set_silent(false);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(a.cycle(), loop::RxStatus::Fresh);
  const loop::CanCounters& c = a.master->can_counters();
  EXPECT_EQ(c.lost, 1u);
  EXPECT_EQ(c.extrapolated, 1u);
  EXPECT_FALSE(a.master->stopped());  // below the feedback timeout: not a fault
  EXPECT_EQ(a.master->drive(6).lost, 1u);
}

TEST(CanBus, FeedbackAfterItsWindowIsLateNotLost) {
  Arm a;
  start_ok(a);
  for (int k = 0; k < 10; ++k) a.cycle();
  a.hold_back = 2;  // A3 answers this SYNC 0.9 periods late (after the master's 0.8-period window)
  a.hold_until = a.next_cycle + 900'000;
  a.cycle();
  a.cycle();
  const loop::CanCounters& c = a.master->can_counters();
  EXPECT_EQ(c.late, 1u);
  EXPECT_EQ(c.lost, 0u);
  EXPECT_EQ(a.master->drive(3).late, 1u);
  EXPECT_FALSE(a.master->stopped());
}

namespace {
// The loop's clock on the fake bus: sleeping advances the bus (the drives, the arm).
struct BusClock {
  FakeBus* bus;
  std::int64_t now_ns() const noexcept { return bus->now; }
  std::int64_t cpu_ns() const noexcept { return bus->now; }
  int sleep_until_ns(std::int64_t t) const noexcept {
    if (t > bus->now) bus->advance(t - bus->now);
    return 0;
  }
};
}  // namespace

// The bus section of a closed loop's report: the robot's bus, its load and the torque quantisation.
void expect_bus_report(const can::Master& master, const robots::Robot& robot, int N, std::int64_t period_ns) {
  nlohmann::json j;
  loop::report_bus(master, j);
  EXPECT_EQ(j["can"]["robot"], robot.name);
  EXPECT_EQ(j["can"]["node_count"], N);
  // The budget is one period's worst case: at 1 kHz the heartbeats in their SYNC slots, at 10 ms (the
  // heartbeat time, 20 ms, under eight periods) every drive's in one period.
  EXPECT_LE(j["can"]["bus_load_percent"].get<double>(), j["can"]["bus_load_budget_percent"].get<double>())
      << "period " << period_ns << " ns";
  std::printf("%s: bus load %.1f %% (budget %.1f %%), worst quantisation %.4f N m (%.4f %% of the smallest effort)\n",
              robot.name.c_str(), j["can"]["bus_load_percent"].get<double>(), j["can"]["bus_load_budget_percent"].get<double>(),
              j["can"]["quantisation"]["worst_nm"].get<double>(),
              j["can"]["quantisation"]["worst_percent_of_smallest_effort"].get<double>());
}

// The product's loop (ControlCycle, command guard with the whole torque, closed-loop MPC) over the
// bus: the arm of N joints tracks its pick-and-place task (`task_file`; empty: the built-in iiwa one)
// through its N drives.
template <int N>
void track_over_the_bus(control::ControllerKind kind, std::int64_t period_ns, long long cycles,
                        const robots::Robot& robot = robots::iiwa14(), const std::string& task_file = "") {
  shell::generic::ProgramTask<N> pt = shell::generic::load_program_task<N>(task_file, {}, robot);
  ASSERT_TRUE(shell::set_control_period(pt, 1e-9 * static_cast<double>(period_ns)));
  const control::generic::TaskConfig<N>& task = pt.task;
  BusArm<N> a(N, 1.0, &task.initial.q, period_ns, robot);
  a.cfg.heartbeat_timeout_ms = a.cfg.heartbeat_ms + 10e-6 * static_cast<double>(period_ns);
  for (std::size_t j = 0; j < N; ++j) a.cfg.max_torque_nm[j] = std::min(a.effort()[j], task.guard.torque_limit(static_cast<int>(j)));
  a.cfg.torque_rate_limit = task.guard.torque_rate_limit;
  a.make_master();
  const solver::generic::RobotModel<N>& model = *robot.arm<N>().model;
  auto controller = control::make_controller(task, kind, model);
  safety::generic::GuardConfig<N> gc = task.guard;
  gc.robot_adds_gravity = a.master->robot_adds_gravity();
  ASSERT_FALSE(gc.robot_adds_gravity);
  safety::generic::CommandGuard<N> guard(gc, robot.arm<N>().limits, model);
  std::string error;
  loop::generic::Measurement<N> first;
  ASSERT_TRUE(a.master->start(2.0, first, error)) << error;
  ASSERT_TRUE(controller->init(first.x));
  BusClock clock{&a.bus};
  loop::generic::ControlCycle<N, BusClock> cycle(*a.master, *controller, guard, first, clock);
  rt::PeriodicTimer<BusClock> timer(period_ns, clock);
  rt::CycleStatsConfig sc;
  sc.sample_capacity = 4000;
  rt::CycleStats stats(sc);
  loop::LoopMonitor monitor(100, nullptr);
  loop::LoopOptions lo;
  lo.max_cycles = cycles;
  task::ArrivalTracker tracker(*task.task, task.control_period_s);
  std::vector<task::Arrival> arrivals;
  // Every joint's torque reaches its drive: at each cycle every drive applies the torque the cycle before
  // sent (within its wire resolution), whatever the joint's effect on the tracked end effector.
  std::array<double, N> sent{}, worst{};
  bool have_sent = false;
  const loop::StopReason st = loop::run_control_loop(cycle, timer, stats, monitor, lo, [&](const loop::generic::CycleRecord<N>& r) noexcept {
    for (std::size_t j = 0; j < N && have_sent; ++j)
      worst[j] = std::max(worst[j], std::abs(a.drives[j]->torque_out() - sent[j]) / a.drives[j]->torque_lsb());
    std::copy(std::begin(r.tau_sent), std::end(r.tau_sent), sent.begin());
    have_sent = r.commanded;
    if (r.rx != loop::RxStatus::Fresh || !tracker.due(r.t)) return;
    solver::Vector3 p;
    model.ee_position(cycle.measurement().x.q, p);
    const task::Arrival x = tracker.arrive(r.t, p);
    if (arrivals.size() < 64) arrivals.push_back(x);
  });
  EXPECT_EQ(st, loop::StopReason::Completed);
  EXPECT_EQ(cycle.counters().hold_cycles, 0u);
  EXPECT_EQ(cycle.counters().commanded, static_cast<std::uint64_t>(cycles));
  EXPECT_EQ(guard.counters().trips, 0u) << "first trip at cycle " << guard.counters().first_trip.cycle << ": "
                                        << safety::to_string(guard.counters().first_trip.reason) << ", joint "
                                        << guard.counters().first_trip.joint << ", value "
                                        << guard.counters().first_trip.value;
  EXPECT_FALSE(a.master->stopped());
  EXPECT_EQ(a.master->can_counters().lost, 0u);
  for (std::size_t j = 0; j < N; ++j) EXPECT_LE(worst[j], 1.0) << "joint " << j + 1 << ": applied torque off the sent one, in LSB";
  int judged = 0;
  for (std::size_t i = 1; i < arrivals.size(); ++i) {  // the first one: from the start pose
    std::printf("arrival %c at %.3f s: %.2f mm\n", arrivals[i].target, arrivals[i].t, arrivals[i].ee_error_mm);
    EXPECT_LT(arrivals[i].ee_error_mm, 5.0);
    ++judged;
  }
  EXPECT_GE(judged, 1);
  expect_bus_report(a.master->master(), robot, N, period_ns);
}


TEST(CanBus, TheMpcTracksThePickAndPlaceTaskOverTheBus) {
  track_over_the_bus<7>(control::ControllerKind::ClosedLoopMpc, kPeriod, 3000);
}

// The UR5's six-joint controller over its six drives (DrivePlant<6>): its own pick-and-place task.
TEST(CanBus, TheUr5sMpcTracksItsPickAndPlaceTaskOverItsSixDrives) {
  track_over_the_bus<6>(control::ControllerKind::ClosedLoopMpc, kPeriod, 3000, robots::get("ur5"),
                        IIWA_TASK_DIR "/ur5_pick_place.yaml");
}

// The HIL steps' set-up in an emulated guest: TSID at 100 Hz (the drives' tick and the arm's step too).
TEST(CanBus, TheTsidTracksAt100HzOverTheBus) {
  track_over_the_bus<7>(control::ControllerKind::Tsid, 10 * kPeriod, 400);
}
