// iiwa-isa-check: the outputs of the generated dynamics and of the controller, on fixed inputs, for the
// ISA path this process runs (--isa avx2|avx512, cmake/isa_paths.cmake). tests/isa/compare_paths.py
// runs it once per path and requires every output to agree within 1e-12 (relative where large).
//
//   iiwa-isa-check [--ticks N] [--out FILE]
//   JSON: {isa, selection, node_pass: [{ddq, dddq_dq, ...} per state], mpc: {ticks, tau: [[7] per tick], q: [7]}}
#include <CLI/CLI.hpp>
#include <control/mpc.hpp>
#include <control/task_config.hpp>
#include <cstdio>
#include <iiwa14/dynamics.hpp>
#include <nlohmann/json.hpp>
#include <random>
#include <rt/isa.hpp>
#include <shell/exit_code.hpp>
#include <shell/report_file.hpp>
#include <sim/robot_sim.hpp>
#include <solver/iiwa_robot.hpp>
#include <vector>

namespace {

template <typename M>
void append(std::vector<double>& out, const M& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) out.push_back(m(i, j));
}

template <typename M>
std::vector<double> column_major(const M& m) {
  std::vector<double> out;
  append(out, m);
  return out;
}

// Every output of the fused node pass at 32 fixed-seed states inside the joint limits, by name.
nlohmann::json node_pass_outputs() {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  nlohmann::json out = nlohmann::json::array();
  for (int s = 0; s < 32; ++s) {
    iiwa14::VectorQ q, v, tau;
    for (int i = 0; i < iiwa14::kNv; ++i) {
      q[i] = 0.9 * iiwa14::kUpperPositionLimit[static_cast<std::size_t>(i)] * unit(rng);
      v[i] = iiwa14::kVelocityLimit[static_cast<std::size_t>(i)] * unit(rng);
      tau[i] = 0.3 * iiwa14::kEffortLimit[static_cast<std::size_t>(i)] * unit(rng);
    }
    iiwa14::NodeData d;
    iiwa14::node_derivatives(q, v, tau, d);
    out.push_back({{"ddq", column_major(d.ddq)}, {"g", column_major(d.g)}, {"dddq_dq", column_major(d.dddq_dq)},
                   {"dddq_dv", column_major(d.dddq_dv)}, {"Minv", column_major(d.Minv)},
                   {"dg_dq", column_major(d.dg_dq)}, {"ee_translation", column_major(d.ee.translation)},
                   {"ee_rotation", column_major(d.ee.rotation)}, {"ee_jacobian", column_major(d.ee_jacobian)},
                   {"ee_linear_velocity", column_major(d.ee_linear_velocity)},
                   {"ee_dvel_dq", column_major(d.ee_dvel_dq)}, {"ee_dvel_dv", column_major(d.ee_dvel_dv)}});
  }
  return out;
}

// The closed-loop MPC on the pick-and-place task and the ideal simulated arm: every tick's command.
bool mpc_outputs(int ticks, nlohmann::json& j) {
  control::TaskConfig task = control::load_task_config(IIWA_DEFAULT_TASK);
  control::MpcController c(task.mpc, solver::iiwa14_robot(), task.task);
  sim::SimConfig sc;
  sc.control_dt = task.control_period_s;
  sim::RobotSim robot(sc);
  robot.reset(task.initial.q, task.initial.v);
  c.init(task.initial);
  nlohmann::json taus = nlohmann::json::array();
  for (int i = 0; i < ticks; ++i) {
    const sim::Measurement& m = robot.measurement();
    iiwa14::VectorQ tau;
    if (c.tick(i * task.control_period_s, {m.q, m.v}, tau) != control::TickStatus::Ok) {
      std::fprintf(stderr, "iiwa-isa-check: the MPC fell back at tick %d (%s)\n", i,
                   solver::to_string(c.last_tick().solver_status));
      return false;
    }
    taus.push_back(column_major(tau));
    robot.step(tau);
  }
  j = {{"ticks", ticks}, {"tau", taus}, {"q", column_major(robot.measurement().q)}};
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"iiwa-isa-check: the dynamics' and the controller's outputs on fixed inputs, for this ISA path"};
  int ticks = 200;
  std::string out = "-";
  app.add_option("--ticks", ticks, "closed-loop MPC ticks")->check(CLI::Range(1, 100000));
  app.add_option("--out", out, "JSON output file (- = stdout)");
  CLI11_PARSE(app, argc, argv);
  const rt::IsaInfo isa = rt::isa_info();
  nlohmann::json j = {{"isa", isa.path}, {"selection", isa.selection}, {"node_pass", node_pass_outputs()}};
  nlohmann::json mpc;
  if (!mpc_outputs(ticks, mpc)) return shell::code(shell::ExitCode::Failed);
  j["mpc"] = mpc;
  return shell::code(shell::write_report("iiwa-isa-check", out, j));
}
