// The controllers read the task only through task/task.hpp: set_task_costs writes its objective node by
// node, and a task the controllers have never heard of (a test's own) drives the MPC and TSID.
#include <gtest/gtest.h>

#include <iiwa14/dynamics.hpp>
#include <sim/robot_sim.hpp>
#include <solver/iiwa_robot.hpp>
#include <task/reach.hpp>

#include "control/controller_factory.hpp"
#include "control/mpc.hpp"
#include "control/task_costs.hpp"
#include "control/task_config.hpp"

namespace {

using task::Vector3;

// A task of this test only: the target moves along a straight line at constant speed, with a weight
// that doubles over each second.
class LineTask final : public task::Task {
 public:
  LineTask(Vector3 a, Vector3 b) : a_(a), b_(b) {}
  const char* kind() const noexcept override { return "line"; }
  task::EeObjective objective(double t, double delta) const noexcept override {
    return {1e3 * (1.0 + t) * delta, target(t + delta), 0.01 * delta};
  }
  Vector3 target(double t) const noexcept override { return a_ + std::min(t, 1.0) * (b_ - a_); }
  task::Checkpoint checkpoint(long i) const noexcept override { return {1.0 + static_cast<double>(i), b_, 'b'}; }
  double period() const noexcept override { return 0.0; }

 private:
  Vector3 a_, b_;
};

TEST(TaskCosts, NodeKGetsTheObjectiveOfItsInterval) {
  const control::TaskConfig cfg = control::load_task_config(IIWA_DEFAULT_TASK);
  solver::FddpSolver s(solver::iiwa14_robot());
  solver::OcpProblem ocp;
  ocp.N = cfg.mpc.horizon;
  ocp.dt = cfg.mpc.node_dt;
  ocp.x0 << cfg.initial.q, cfg.initial.v;
  ocp.set_costs(control::mpc_running_costs(cfg.mpc), control::mpc_running_costs(cfg.mpc));
  ASSERT_EQ(s.init(ocp), solver::Status::Ok);
  const LineTask line(Vector3(0.5, 0.1, 0.6), Vector3(0.5, -0.1, 0.7));
  for (const task::Task* t : {static_cast<const task::Task*>(&line), cfg.task.get()}) {
    ASSERT_EQ(control::set_task_costs(s, *t, 0.37), solver::Status::Ok);
    for (int k = 0; k <= ocp.N; ++k) {
      const task::EeObjective e = t->objective(0.37 + k * ocp.dt, ocp.dt);
      EXPECT_EQ(s.problem().node(k).ee_position_weight, e.position_weight) << t->kind() << " " << k;
      EXPECT_EQ(s.problem().node(k).ee_position_target, e.target) << t->kind() << " " << k;
      EXPECT_EQ(s.problem().node(k).ee_velocity_weight, e.velocity_weight) << t->kind() << " " << k;
    }
  }
}

// Closed-loop MPC and TSID on the simulated arm, each pursuing a task defined here (MPC) or the reach
// task (TSID): the end effector ends at the target.
TEST(TaskCosts, ControllersPursueATaskTheyDoNotKnow) {
  control::TaskConfig cfg = control::load_task_config(IIWA_DEFAULT_TASK);
  iiwa14::Placement ee0;
  iiwa14::ee_placement(cfg.initial.q, ee0);
  const Vector3 goal = ee0.translation + Vector3(0.0, 0.1, -0.05);
  task::ReachParams rp;
  rp.target = goal;
  for (const auto& [kind, t] : {std::pair{control::ControllerKind::ClosedLoopMpc,
                                          std::shared_ptr<const task::Task>(std::make_shared<LineTask>(ee0.translation, goal))},
                                std::pair{control::ControllerKind::Tsid,
                                          std::shared_ptr<const task::Task>(std::make_shared<task::ReachTask>(rp))}}) {
    cfg.task = t;
    auto c = control::make_controller(cfg, kind, solver::iiwa14_robot());
    sim::SimConfig sc;
    sc.control_dt = cfg.control_period_s;
    sim::RobotSim robot(sc);
    robot.reset(cfg.initial.q, cfg.initial.v);
    ASSERT_TRUE(c->init(cfg.initial));
    control::VectorQ tau;
    for (int k = 0; k < 2000; ++k) {
      const sim::Measurement& m = robot.measurement();
      ASSERT_EQ(c->tick(m.t, {m.q, m.v}, tau), control::TickStatus::Ok) << t->kind() << " tick " << k;
      robot.step(tau);
    }
    iiwa14::Placement ee;
    iiwa14::ee_placement(robot.q(), ee);
    EXPECT_LT((ee.translation - goal).norm(), 5e-3) << t->kind();
  }
}

}  // namespace
