// The controllers' common interface. tick() returns the torque to SEND to the robot, gravity
// excluded (the KUKA controller adds g(q) itself, Kleff et al. eq. 17-18). Every tick() is
// allocation-free; a non-finite measurement or result switches to the damped hold.
#pragma once

#include <iiwa14/dynamics.hpp>

namespace control {

using iiwa14::VectorQ;

struct JointState {
  VectorQ q;
  VectorQ v;
};

enum class TickStatus {
  Ok,
  Fallback,  // damped hold: the measurement or the computed torque was not usable
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const noexcept = 0;
  // Prepares for a run starting at x0 (may allocate: called before the real-time loop).
  virtual bool init(const JointState& x0) = 0;
  // One control tick at time t (s since init) with the measured state.
  virtual TickStatus tick(double t, const JointState& measured, VectorQ& tau_cmd) noexcept = 0;
};

// The safe fallback: tau = -D v, or zero torque when v itself is not finite (the robot's own
// gravity compensation then holds the arm).
inline void damped_hold(const VectorQ& v, double damping, VectorQ& tau_cmd) noexcept {
  if (v.allFinite()) {
    tau_cmd = -damping * v;
  } else {
    tau_cmd.setZero();
  }
}

}  // namespace control
