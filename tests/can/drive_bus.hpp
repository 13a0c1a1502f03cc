// Firmware drives on the in-process fake bus (fake_bus.hpp): the ground the bus tests' fixtures stand on.
// One port per drive and the master's, the firmware's clock on the bus's; whenever a port waits the drives
// handle their frames, and every `period` they run their control tick, then `on_tick` (the simulated arm's
// step, when there is one). The fixture owns the motors the drives act on (their own, or an arm's).
#pragma once

#include <can/master.hpp>
#include <firmware/drive.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fake_bus.hpp"

namespace testbus {

struct DriveBus {
  FakeBus bus;
  FakePort master_port{bus};
  std::vector<std::unique_ptr<FakePort>> ports;
  FakeMicros<firmware::Clock> clock{bus};
  std::vector<std::unique_ptr<firmware::Drive>> drives;
  std::int64_t period = 1'000'000;  // the drives' control tick and the master's cycle (ns)
  std::int64_t next_tick = 0, next_cycle = 0;
  std::function<void()> on_tick;  // after the drives' tick
  // Whether drive `i` handles its frames at time t (a slow or deaf drive); empty: every drive, always.
  std::function<bool(std::size_t i, std::int64_t t)> handles_frames;

  DriveBus() = default;
  DriveBus(const DriveBus&) = delete;  // bus.env and the drives' HALs point into this object
  DriveBus& operator=(const DriveBus&) = delete;

  // Drive `node` (rated torque 0x6076 `rated_nm`) on its own port, acting on `motor`.
  void add_drive(int node, double rated_nm, firmware::Motor& motor) {
    ports.push_back(std::make_unique<FakePort>(bus));
    firmware::DriveConfig dc;
    dc.node = static_cast<std::uint8_t>(node);
    dc.rated_torque_nm = rated_nm;
    drives.push_back(std::make_unique<firmware::Drive>(dc, firmware::Hal{*ports.back(), clock, motor}));
  }
  // The bus runs from here on: every drive started, their first tick one period later.
  void start_drives() {
    bus.env = [this](std::int64_t now) {
      for (std::size_t i = 0; i < drives.size(); ++i)
        if (!handles_frames || handles_frames(i, now)) drives[i]->process_frames();
      while (now >= next_tick) {
        for (auto& d : drives) d->poll();
        if (on_tick) on_tick();
        next_tick += period;
      }
    };
    next_tick = bus.now + period;
    for (auto& d : drives) d->start();
  }

  // The master's start-up on this bus (at most `timeout_s`), the first cycle one period later. Empty, or
  // the master's error.
  std::string start(can::Master& m, double timeout_s) {
    can::BusState first;
    std::string error;
    if (!m.start(timeout_s, first, error)) return error.empty() ? "start failed" : error;
    next_cycle = bus.now + period;
    return {};
  }
  // One cycle of the master: its measurement in `s`, then `tau` sent when it was fresh.
  can::CycleStatus cycle(can::Master& m, const can::JointTorques& tau, can::BusState& s) {
    bus.advance(next_cycle - bus.now);
    const can::CycleStatus st = m.receive(next_cycle, s);
    if (st == can::CycleStatus::Fresh) m.send(tau);
    next_cycle += period;
    return st;
  }
};

}  // namespace testbus
