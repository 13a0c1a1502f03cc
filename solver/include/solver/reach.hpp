// The paper's static reaching task: hold still at q0, bring the end effector to a target (dt = 0.03, state
// regularisation around x0, control regularisation around g(q0), state-limit barrier from the robot's
// limits, terminal weight 100 on the target). For any robot (generic::make_reach_problem with its q0,
// target and limits); make_reach_problem is the iiwa 14's, the 'reach-n30' problem of
// shared/reference/reach_public.json (any N): q0 = [0.1, 0.7, 0, 0.7, -0.5, 1.5, 0], target
// (0.45, 0.15, 1.0), the URDF limits.
#pragma once

#include <memory>

#include "solver/problem.hpp"

namespace solver {

struct ReachOptions {
  int N = 30;
  bool gravity_q_and_velocity = false;  // 'reach-n30-gravq-vel': u - g(q) reference, ee velocity cost
};

namespace generic {

// A robot's reach: where it starts, where the end effector goes, its joint limits (the barrier).
template <int Nq>
struct ReachTask {
  VectorQ<Nq> q0 = VectorQ<Nq>::Zero();
  Vector3 target = Vector3::Zero();
  JointLimits<Nq> limits{};
};
// On the heap (an OcpProblem is ~75 kB).
template <int Nq>
std::unique_ptr<OcpProblem<Nq>> make_reach_problem(const ReachTask<Nq>& task, const ReachOptions& options);

}  // namespace generic

// The iiwa 14's reach-n30: its task and problem.
generic::ReachTask<kNq> iiwa14_reach_task();
// The UR5's reach (6 joints): elbow up, tool pointing down, q0 = [0, -1.2, 1.4, -1.8, -1.57, 0]; the
// target (0.4, 0.2, 0.4) is 0.26 m from the start and 0.55 m from the shoulder (its reach: 0.85 m).
generic::ReachTask<6> ur5_reach_task();
std::unique_ptr<OcpProblem> make_reach_problem(const ReachOptions& options);

}  // namespace solver
