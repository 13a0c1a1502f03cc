// Every public reference problem against Crocoddyl 3.0.1's result: reach_public.json (SolverFDDP) and
// box_public.json (torque limits, SolverBoxFDDP). Cost to 1e-6 relative, ee_final to 1e-4 m, iterations
// and convergence exactly, us_0 / xs_N within the precision figures of the file's doc, the stopping value
// to 1 %, a tightly converged solve against the same figures, and for the box problems the controls at a
// bound (the active set) as the doc lists them.
#include <gtest/gtest.h>

#include <fstream>
#include <tuple>
#include <nlohmann/json.hpp>

#include "solver/iiwa_robot.hpp"
#include "solver/problem_json.hpp"
#include "solver/reach.hpp"

using namespace solver;

namespace {

nlohmann::json load_reference(const char* path = IIWA_REFERENCE_FILE) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

struct Result {
  Status status;
  int iterations;
  double cost, stop;
  Vector3 ee;
  VectorU u0;
  VectorX xN;
  std::vector<VectorU> us;
};

Result solve(const ProblemSpec& spec, double stop_threshold = 0.0, int max_iterations = -1) {
  const RobotModel& robot = iiwa14_robot();
  auto solver = std::make_unique<FddpSolver>(robot);
  SolverOptions opt = spec.options;
  if (stop_threshold > 0.0) opt.stop_threshold = stop_threshold;
  if (max_iterations > 0) opt.max_iterations = max_iterations;
  EXPECT_EQ(solver->init(*spec.problem, opt), Status::Ok);
  const OcpProblem& pr = *spec.problem;
  std::vector<VectorX> xs(static_cast<std::size_t>(pr.N + 1), pr.x0);
  VectorU g;
  robot.gravity(pr.x0.head<kNq>(), g);
  std::vector<VectorU> us(static_cast<std::size_t>(pr.N), g);
  Result r;
  r.status = solver->solve(xs, us, false);
  r.iterations = solver->info().iterations;
  r.cost = solver->info().cost;
  r.stop = solver->info().stop;
  r.xN = solver->xs().back();
  r.u0 = solver->us().front();
  r.us.assign(solver->us().begin(), solver->us().end());
  robot.ee_position(r.xN.head<kNq>(), r.ee);
  return r;
}

template <int n>
Eigen::Matrix<double, n, 1> vec(const nlohmann::json& j) {
  Eigen::Matrix<double, n, 1> v;
  for (int i = 0; i < n; ++i) v(i) = j.at(static_cast<std::size_t>(i)).get<double>();
  return v;
}

}  // namespace

// (file, problem index)
using ReferenceCase = std::tuple<const char*, int>;
class Reference : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(Reference, MatchesCrocoddyl) {
  const char* path = std::get<0>(GetParam());
  const nlohmann::json ref = load_reference(path);
  const ProblemFile file = read_problem_file(path);
  ASSERT_TRUE(file.ok()) << file.error;
  const std::size_t i = static_cast<std::size_t>(std::get<1>(GetParam()));
  ASSERT_LT(i, file.problems.size());
  ASSERT_EQ(file.problems.size(), ref["problems"].size());
  const ProblemSpec& spec = file.problems[i];
  const nlohmann::json& exp = ref["problems"][i]["expected"];
  const nlohmann::json& prec = ref["doc"]["precision"]["per_problem"][spec.name];
  SCOPED_TRACE(spec.name);

  const Result r = solve(spec);
  EXPECT_EQ(r.status == Status::Converged, exp["converged"].get<bool>());
  EXPECT_EQ(r.iterations, exp["iterations"].get<int>());
  const double cost = exp["cost"].get<double>();
  EXPECT_LE(std::abs(r.cost - cost), 1e-6 * cost) << r.cost << " vs " << cost;
  EXPECT_LE((r.ee - vec<3>(exp["ee_final"])).lpNorm<Eigen::Infinity>(), 1e-4);
  // Both solves stop within the doc's precision of the tight optimum; compare with twice that.
  EXPECT_LE((r.u0 - vec<kNu>(exp["us_0"])).lpNorm<Eigen::Infinity>(), 2.0 * prec["max_abs_d_us_0"].get<double>());
  EXPECT_LE((r.xN - vec<kNx>(exp["xs_N"])).lpNorm<Eigen::Infinity>(), 2.0 * prec["max_abs_d_xs_N"].get<double>());
  EXPECT_NEAR(r.stop, exp["stop"].get<double>(), 0.01 * exp["stop"].get<double>());

  const OcpProblem& pr = *spec.problem;
  if (pr.has_torque_limits) {
    // The active set: which (node, joint) controls sit at a bound (within 1e-9 Nm), per joint.
    const nlohmann::json& active = ref["doc"]["torque_limits_active"]["per_problem"][spec.name];
    std::vector<int> per_joint(kNu, 0);
    for (const VectorU& u : r.us) {
      for (int j = 0; j < kNu; ++j) {
        EXPECT_GE(u(j), pr.u_lower(j));
        EXPECT_LE(u(j), pr.u_upper(j));
        if (u(j) - pr.u_lower(j) <= 1e-9 || pr.u_upper(j) - u(j) <= 1e-9) ++per_joint[static_cast<std::size_t>(j)];
      }
    }
    EXPECT_EQ(per_joint, active["per_joint_A1_to_A7"].get<std::vector<int>>());
  }

  // Tight solve: the expected values differ from the tight optimum by at most the precision figures.
  const Result t = solve(spec, 1e-12, 2000);
  EXPECT_EQ(t.status, Status::Converged);
  EXPECT_EQ(t.iterations, prec["tight_iterations"].get<int>());
  EXPECT_NEAR(cost - t.cost, prec["cost_minus_tight"].get<double>(), 1e-11);
  EXPECT_LE((t.u0 - vec<kNu>(exp["us_0"])).lpNorm<Eigen::Infinity>(), 1.5 * prec["max_abs_d_us_0"].get<double>());
  EXPECT_LE((t.xN - vec<kNx>(exp["xs_N"])).lpNorm<Eigen::Infinity>(), 1.5 * prec["max_abs_d_xs_N"].get<double>());
}
INSTANTIATE_TEST_SUITE_P(ReachPublic, Reference,
                         ::testing::Combine(::testing::Values(IIWA_REFERENCE_FILE), ::testing::Values(0, 1, 2)));
// Torque limits: box-FDDP against SolverBoxFDDP. Before the box-QP followed Crocoddyl 3.0.1's (a Newton
// step before the free-gradient test, its line-search test), two of these ran to 500 iterations.
INSTANTIATE_TEST_SUITE_P(BoxPublic, Reference,
                         ::testing::Combine(::testing::Values(IIWA_BOX_REFERENCE_FILE), ::testing::Values(0, 1, 2)));

TEST(Reference, BoxFileHasTheThreeDocumentedProblems) {
  // Guards the parameter list above against a changed file.
  const ProblemFile file = read_problem_file(IIWA_BOX_REFERENCE_FILE);
  ASSERT_TRUE(file.ok()) << file.error;
  ASSERT_EQ(file.problems.size(), 3u);
  for (const ProblemSpec& s : file.problems) EXPECT_TRUE(s.problem->has_torque_limits) << s.name;
}

TEST(Reference, ExactLwaDerivativeGivesADifferentStationaryPoint) {
  // With the exact d(J v)/dq the gravq-vel problem converges to a nearby, slightly lower optimum:
  // the reference really depends on the Pinocchio convention (and the flag really switches it).
  const ProblemFile file = read_problem_file(IIWA_REFERENCE_FILE);
  ASSERT_TRUE(file.ok());
  ProblemSpec spec;
  spec.name = file.problems[2].name;
  spec.options = file.problems[2].options;
  spec.problem = std::make_unique<OcpProblem>(*file.problems[2].problem);
  for (int k = 0; k <= spec.problem->N; ++k) spec.problem->nodes[static_cast<std::size_t>(k)].ee_velocity_pinocchio_dq = false;
  const Result r = solve(spec);
  const double cost = load_reference()["problems"][2]["expected"]["cost"].get<double>();
  EXPECT_EQ(r.status, Status::Converged);
  EXPECT_LT(r.cost, cost - 1e-6 * cost);
  EXPECT_GT(r.cost, cost - 1e-3 * cost);
}

TEST(Reference, BuiltInReachProblemIsTheReferenceProblem) {
  const ProblemFile file = read_problem_file(IIWA_REFERENCE_FILE);
  ASSERT_TRUE(file.ok());
  for (int i : {0, 1, 2}) {
    const OcpProblem& a = *file.problems[static_cast<std::size_t>(i)].problem;
    ReachOptions o;
    o.N = a.N;
    o.gravity_q_and_velocity = i == 2;
    const auto b = make_reach_problem(o);
    ASSERT_EQ(a.N, b->N);
    EXPECT_EQ(a.dt, b->dt);
    EXPECT_EQ(a.x0, b->x0);
    EXPECT_EQ(a.has_torque_limits, b->has_torque_limits);
    for (int k = 0; k <= a.N; ++k) {
      const NodeCosts& x = a.node(k);
      const NodeCosts& y = b->node(k);
      SCOPED_TRACE(k);
      EXPECT_EQ(x.ee_position_weight, y.ee_position_weight);
      EXPECT_EQ(x.ee_position_target, y.ee_position_target);
      EXPECT_EQ(x.ee_velocity_weight, y.ee_velocity_weight);
      EXPECT_EQ(x.state_weight, y.state_weight);
      EXPECT_EQ(x.state_ref, y.state_ref);
      EXPECT_EQ(x.state_activation, y.state_activation);
      EXPECT_EQ(x.control_weight, y.control_weight);
      if (x.control_weight != 0.0) {
        EXPECT_EQ(x.control_ref, y.control_ref);
        EXPECT_EQ(x.control_ref_value, y.control_ref_value);
      }
      EXPECT_EQ(x.limits_weight, y.limits_weight);
      EXPECT_EQ(x.limits_lower, y.limits_lower);
      EXPECT_EQ(x.limits_upper, y.limits_upper);
    }
  }
}
