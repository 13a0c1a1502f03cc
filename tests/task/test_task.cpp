// The task (task/): the pick-and-place objective (the paper's eq. 12-16), its checkpoints, the arrivals
// metric and the task section of a task file.
#include <gtest/gtest.h>

#include <cmath>
#include <task/arrivals.hpp>
#include <task/pick_place.hpp>
#include <task/task_reader.hpp>

namespace {

using task::Vector3;

task::PickPlaceParams unit_targets() {
  task::PickPlaceParams pp;
  pp.target_a = Vector3(1, 0, 0);
  pp.target_b = Vector3(0, 1, 0);
  return pp;
}

TEST(PickPlace, WeightScheduleFollowsTheHalfCycles) {
  const task::PickPlaceTask t(unit_targets());
  const double dt = 0.03;
  // early in a's half cycle: tiny weight, target a
  task::EeObjective w = t.objective(0.1, dt);
  EXPECT_EQ(w.target, Vector3(1, 0, 0));
  EXPECT_NEAR(w.position_weight, (std::exp(40 * (0.13 - 0.85)) - std::exp(40 * (0.1 - 0.85))) / 40, 1e-15);
  // late in b's half cycle
  w = t.objective(1.9, dt);
  EXPECT_EQ(w.target, Vector3(0, 1, 0));
  EXPECT_NEAR(w.position_weight, (std::exp(40 * (0.93 - 0.85)) - std::exp(40 * (0.9 - 0.85))) / 40, 1e-12);
  EXPECT_NEAR(w.velocity_weight, 0.02 * w.position_weight, 1e-15);
  // an interval across the a -> b switch mixes both targets, dominated by a (high end-of-cycle weight)
  w = t.objective(0.99, dt);
  EXPECT_GT(w.target.x(), 0.9);
  EXPECT_GT(w.target.y(), 0.0);
  EXPECT_NEAR(w.target.x() + w.target.y(), 1.0, 1e-12);
  // periodic
  EXPECT_NEAR(t.objective(0.99 + 2.0, dt).position_weight, w.position_weight, 1e-9);
  // weight_scale scales both weights
  task::PickPlaceParams scaled = unit_targets();
  scaled.weight_scale = 1000.0;
  const task::EeObjective ws = task::PickPlaceTask(scaled).objective(1.9, dt);
  EXPECT_NEAR(ws.position_weight, 1000.0 * t.objective(1.9, dt).position_weight, 1e-9);
  EXPECT_NEAR(ws.velocity_weight, 0.02 * ws.position_weight, 1e-12);
}

TEST(PickPlace, CheckpointsAreTheHalfCycleEndsWithTheirTargets) {
  const task::PickPlaceTask t(unit_targets());
  for (long i = 0; i < 6; ++i) {
    const task::Checkpoint c = t.checkpoint(i);
    EXPECT_DOUBLE_EQ(c.t, 1.0 * static_cast<double>(i + 1));  // Tc = 2 s
    EXPECT_EQ(c.label, i % 2 == 0 ? 'a' : 'b');
    EXPECT_EQ(c.target, i % 2 == 0 ? Vector3(1, 0, 0) : Vector3(0, 1, 0));
    // during the half cycle that ends at the checkpoint, the task heads for its target
    EXPECT_EQ(t.target(c.t - 0.5), c.target);
  }
  EXPECT_EQ(t.half_cycle(-0.1), -1);
  EXPECT_EQ(t.target(-0.1), Vector3(0, 1, 0));
}

TEST(PickPlace, InvalidParametersAreRefusedByName) {
  task::PickPlaceParams p = unit_targets();
  p.cycle_period = 0.0;
  EXPECT_STREQ(task::validate(p), "cycle_period");
  EXPECT_THROW(task::PickPlaceTask{p}, std::invalid_argument);
  p = unit_targets();
  p.target_b.y() = NAN;
  EXPECT_STREQ(task::validate(p), "target_b");
  p = unit_targets();
  p.epsilon = -1;
  EXPECT_STREQ(task::validate(p), "epsilon");
  EXPECT_EQ(task::validate(unit_targets()), nullptr);
}

TEST(Arrivals, MeasuresTheEndEffectorAtEachCheckpoint) {
  const task::PickPlaceTask t(unit_targets());
  task::ArrivalTracker tracker(t, 1e-3);
  EXPECT_FALSE(tracker.due(0.9980));
  EXPECT_TRUE(tracker.due(0.9995));  // within half a control period of t = 1 s
  const task::Arrival a = tracker.arrive(0.9995, Vector3(1, 0, 0.002));
  EXPECT_EQ(a.target, 'a');
  EXPECT_DOUBLE_EQ(a.t, 0.9995);
  EXPECT_NEAR(a.ee_error_mm, 2.0, 1e-12);
  EXPECT_FALSE(tracker.due(1.5));  // the next one is at 2 s, target b
  const task::Arrival b = tracker.arrive(2.0, Vector3(0, 1, 0));
  EXPECT_EQ(b.target, 'b');
  EXPECT_EQ(b.ee_error_mm, 0.0);
  EXPECT_EQ(task::ArrivalTracker::count(t, 10.0), 10);
  EXPECT_EQ(task::ArrivalTracker::count(t, 0.5), 0);
}

std::shared_ptr<const task::Task> read(const std::string& yaml, const task::Reachability& r = {}) {
  task::ConfigDocument doc(yaml, "t.yaml");
  task::Section top = doc.top();
  auto t = task::read_task(top, r);
  top.finish();
  return t;
}

constexpr const char* kPickPlace =
    "task: {target_a: [0.5, 0.1, 0.6], target_b: [0.5, -0.1, 0.6], cycle_period: 2, alpha: 40, beta: 0.85,"
    " epsilon: 0.02, weight_scale: 1000}\n";

TEST(TaskReader, ReadsThePickPlaceSectionWithOrWithoutItsKind) {
  for (const std::string& yaml : {std::string(kPickPlace),
                                 std::string("task: {kind: pick_place, target_a: [0.5, 0.1, 0.6], target_b: [0.5, -0.1, 0.6],"
                                             " cycle_period: 2, alpha: 40, beta: 0.85, epsilon: 0.02, weight_scale: 1000}\n")}) {
    const auto t = read(yaml);
    ASSERT_NE(t, nullptr);
    EXPECT_STREQ(t->kind(), "pick_place");
    const auto& pp = dynamic_cast<const task::PickPlaceTask&>(*t).params();
    EXPECT_EQ(pp.target_b, Vector3(0.5, -0.1, 0.6));
    EXPECT_EQ(pp.weight_scale, 1000.0);
  }
}

TEST(TaskReader, RefusesAnUnknownKindAKeyAndAnUnreachableTargetByName) {
  auto message = [](const std::string& yaml, const task::Reachability& r = {}) {
    try {
      read(yaml, r);
    } catch (const task::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("task: {kind: circle}\n").find("key 'task.kind': must be one of pick_place"), std::string::npos);
  const std::string extra = std::string(kPickPlace).replace(std::string(kPickPlace).find('}'), 1, ", speed: 3}");
  EXPECT_NE(message(extra).find("key 'task.speed': unknown key"), std::string::npos);
  const auto far = [](const Vector3& p) { return p.y() < 0 ? std::string("out of reach") : std::string(); };
  EXPECT_NE(message(kPickPlace, far).find("key 'task.target_b': out of reach"), std::string::npos);
  EXPECT_NE(message("task: {target_a: [0.5, 0.1, 0.6]}\n").find("key 'task.target_b': missing"), std::string::npos);
}

}  // namespace
