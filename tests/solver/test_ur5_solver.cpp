// FDDP on a 6-joint robot (the solver's generic::FddpSolver<6>) with the generated UR5: its reach task
// (solver/reach.hpp) solved from a zero warm start converges and puts the end effector on the target;
// the solve allocates nothing; the trajectory satisfies the dynamics (no gaps).
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "../support/alloc_counter.hpp"
#include "robot_cases.hpp"
#include "solver/fddp.hpp"
#include "solver/node.hpp"

namespace solver::generic {
namespace {

constexpr int kUr5 = solver_test::Ur5::kNq;

// FDDP from a zero warm start (x = 0, u = 0: infeasible) converges, allocation-free, to a trajectory that
// is a rollout of its controls from x0 and ends with the end effector within tol of the target.
void expect_solved(const RobotModel<kUr5>& robot, const OcpProblem<kUr5>& pr, const Vector3& target, double tol) {
  FddpSolver<kUr5> s(robot);
  ASSERT_EQ(s.init(pr), Status::Ok);
  const auto N = static_cast<std::size_t>(pr.N);
  const std::vector<VectorX<kUr5>> xs(N + 1, VectorX<kUr5>::Zero());
  const std::vector<VectorU<kUr5>> us(N, VectorU<kUr5>::Zero());
  Status st = Status::NotInitialised;
  EXPECT_EQ(testing_support::allocations_during([&] { st = s.solve(xs, us, false, 200); }), 0u);
  ASSERT_EQ(st, Status::Converged) << to_string(st) << " after " << s.info().iterations << " iterations";
  EXPECT_TRUE(s.info().is_feasible);
  EXPECT_LT(s.info().stop, pr.N * 1e-9);
  EXPECT_EQ(s.xs()[0], pr.x0);
  for (std::size_t k = 0; k < N; ++k) {
    VectorX<kUr5> xn;
    running_calc(robot, pr.node(static_cast<int>(k)), pr.dt, s.xs()[k], s.us()[k], xn);
    EXPECT_LT((xn - s.xs()[k + 1]).norm(), 1e-9) << "node " << k;
  }
  Vector3 pN;
  robot.ee_position(s.xs()[N].template head<kUr5>(), pN);
  EXPECT_LT((pN - target).norm(), tol) << pN.transpose() << " after " << s.info().iterations << " iterations";
}

TEST(Ur5Reach, FddpConvergesFromAZeroWarmStartToTheTarget) {
  const RobotModel<kUr5>& robot = solver_test::Ur5::robot();
  const ReachTask<kUr5> task = solver_test::Ur5::reach();
  ReachOptions o;
  o.N = 30;
  auto pr = make_reach_problem(task, o);
  // The target is where the arm is not (0.26 m from the start) and within its workspace: nearer the
  // shoulder (the origin of the link joint 2 moves) than the end effector at q = 0.
  Vector3 p0;
  robot.ee_position(task.q0, p0);
  ASSERT_GT((p0 - task.target).norm(), 0.25);
  std::array<ur5::Model::Placement, ur5::Model::kNumFrames> frames;
  ur5::Model::link_placements(ur5::Model::VectorQ::Zero(), frames);
  const Vector3 shoulder = frames[static_cast<std::size_t>(ur5::Model::kJointFrame[1])].translation;
  const double reach = (frames[static_cast<std::size_t>(ur5::Model::kEeFrame)].translation - shoulder).norm();
  EXPECT_NEAR(reach, 0.85, 0.05);
  EXPECT_LT((task.target - shoulder).norm(), 0.75 * reach) << (task.target - shoulder).norm();

  // With the paper's terminal weight (100) the regularisation (toward x0 and g(q0)) leaves the end
  // effector ~1 cm short; with 1e4 it is on the target.
  expect_solved(robot, *pr, task.target, 0.02);
  pr->terminal().ee_position_weight = 1e4;
  expect_solved(robot, *pr, task.target, 1e-3);
}

}  // namespace
}  // namespace solver::generic
