// The robots the solver's robot-dependent tests run on, one type each for typed tests: the KUKA iiwa 14
// (7 joints, the solver's default instantiation) and the UR5 (6 joints, solver::generic<6>), each with its
// generated RobotModel adapter, its reach task (start, target within its workspace, URDF limits) and the
// state index of a joint beyond its limits for the barrier samples.
#pragma once

#include <ur5/dynamics.hpp>

#include "solver/generated_robot.hpp"
#include "solver/iiwa_robot.hpp"
#include "solver/reach.hpp"

namespace solver_test {

struct Iiwa14 {
  static constexpr int kNq = 7;
  static const char* name() { return "iiwa14"; }
  static const solver::generic::RobotModel<kNq>& robot() { return solver::iiwa14_robot(); }
  static solver::generic::ReachTask<kNq> reach() { return solver::iiwa14_reach_task(); }
};

struct Ur5 {
  static constexpr int kNq = 6;
  static const char* name() { return "ur5"; }
  static const solver::generic::RobotModel<kNq>& robot() {
    static const solver::GeneratedRobot<ur5::Model> r;
    return r;
  }
  static solver::generic::ReachTask<kNq> reach() { return solver::ur5_reach_task(); }
};

}  // namespace solver_test
