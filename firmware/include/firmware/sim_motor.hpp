// The simulated-motor HAL: one joint of a simulated arm as the drive sees it. The plant (iiwa-drive-sim)
// writes the joint's measured position after every integration step and reads the torque and the brake
// the firmware set; the encoder quantises the position to can::kCountsPerRev counts per revolution.
// A fault can make the encoder fail. Header-only, no allocation.
#pragma once

#include <can/drive_protocol.hpp>

#include "firmware/hal.hpp"

namespace firmware {

class SimMotor final : public Motor {
 public:
  void set_torque(double nm) noexcept override { torque_ = nm; }
  void set_brake(bool engaged) noexcept override { brake_ = engaged; }
  EncoderReading read_encoder() noexcept override { return {can::rad_to_counts(position_), encoder_ok_}; }

  // The plant's side.
  void set_position(double rad) noexcept { position_ = rad; }
  void set_encoder_ok(bool ok) noexcept { encoder_ok_ = ok; }
  double torque() const noexcept { return torque_; }
  bool brake() const noexcept { return brake_; }

 private:
  double torque_ = 0.0;
  bool brake_ = true;
  double position_ = 0.0;
  bool encoder_ok_ = true;
};

}  // namespace firmware
