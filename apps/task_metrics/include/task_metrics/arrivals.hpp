// The pick-and-place task's tracking metric, for every program that runs the task (the real-time
// controller's report, the simulated closed loop's score): at the end of every half cycle
// (t = h Tc/2, solver/pick_place.hpp) the end effector should be at the target of the half cycle that
// ends; ArrivalTracker measures how far it is. update() is called with the time of each measured
// configuration; when that time reaches the next half-cycle end (within half a control period) it fills
// `out` and returns true. noexcept, no allocation (real-time loops); the robot model gives the EE.
#pragma once

#include <iiwa_solver/pick_place.hpp>
#include <iiwa_solver/robot_model.hpp>

namespace task_metrics {

struct Arrival {
  double t;
  char target;  // 'a' or 'b'
  double ee_error_mm;
};

class ArrivalTracker {
 public:
  ArrivalTracker(const iiwa_solver::PickPlaceParams& task, double control_dt, const iiwa_solver::RobotModel& robot) noexcept
      : task_(task), half_(0.5 * task.cycle_period), dt_(control_dt), robot_(robot) {}
  bool update(double t, const iiwa_solver::VectorQ& q, Arrival& out) noexcept;

 private:
  iiwa_solver::PickPlaceParams task_;
  double half_, dt_;
  const iiwa_solver::RobotModel& robot_;
  long next_ = 1;  // the next arrival is at next_ * half_ (the end of half cycle next_ - 1)
};

}  // namespace task_metrics
