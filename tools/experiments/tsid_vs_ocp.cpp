// iiwa-tsid-vs-ocp: the Appendix of Kleff et al. (ICRA 2021): a one-node (N = 1) OCP and the TSID
// controller of eq. 19 give (almost) the same torque when the TSID gains are derived from the OCP.
//
// The N = 1 OCP at time t and state x0 = (q, v) (control/mpc.cpp's problem with horizon 1):
//   min_u  delta * l_run(x0, u) + l_term(x1),   x1 = f(x0, u):  a = M^-1 (u - b),  v1 = v + delta a,
//                                                                q1 = q + delta v + delta^2 a
//   delta * l_run(x0, u) = R delta / 2 |u - g(q)|^2 + (terms of x0 only: constant in u)
//   l_term(x1) = w_p/2 |p(q1) - p*|^2 + eps w_p/2 |J(q1) v1|^2
//              + s/2 (Q_q |q1 - q_ref|^2 + Q_v |v1|^2) + barrier(x1)
// (w_p, p*: the pick-and-place weight and target of the terminal node, i.e. of [t + delta, t + 2 delta];
// s = ocp.state_weight). With u = M a + b (exact: the affine bijection the TSID uses), expand to second
// order in delta around x0, writing e = p - p*, pdot = J v, h = Jdot v = d(Jv)/dq v:
//   p(q1)      = p + delta pdot + delta^2 (J a + h/2) + O(delta^3)     (the curvature term is h/2)
//   J(q1) v1   = pdot + delta (J a + h) + O(delta^2)
// Both residuals are affine in y = J a with scalar coefficients (delta^2, delta), so the task part is
// exactly one square:  w_task/2 |J a + c h - a_task|^2 + const, with
//   w_task = w_p (delta^4 + eps delta^2),   a_task = Kp (p* - p) - Kd pdot,
//   Kp = 1 / (delta^2 + eps),   Kd = (delta + eps/delta) / (delta^2 + eps) = 1 / delta,
//   c  = (delta^2/2 + eps) / (delta^2 + eps)   (TSID uses c = 1: the 'Jdot v' mismatch, 1 - c).
// The posture part is exact (q1, v1 are affine in a):
//   w_post = s (Q_q delta^4 + Q_v delta^2),   a_post = Kp_post (q_ref - q) - Kd_post v,
//   Kp_post = Q_q / (Q_q delta^2 + Q_v),      Kd_post = 1 / delta,
// and the control regularisation is TSID's torque term with w_tau = R delta (also exact).
// What remains: the O(delta^3) terms of p(q1) (delta^3 v^T H a, delta^4 a^T H a / 2, J(q1) - J in the
// velocity residual), the c h mismatch, and the barrier if x1 leaves the limits.
//
// The tool (1) samples states from an iiwa-sim CSV log, solves the N = 1 OCP at each to convergence
// with FddpSolver (from the quasi-static guess) and computes the matched TSID torque (TsidController
// with TsidParams built for that sample's w_p), also with the Jdot term scaled to c (by shifting the
// TSID target: Kp (p*' - p) = Kp (p* - p) + (1 - c) h); (2) optionally runs the matched TSID in closed
// loop with time-varying gains (new TsidParams every tick), scored like iiwa-sim, and writes a CSV
// with iiwa-sim's columns.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <closed_loop/closed_loop.hpp>
#include <cmath>
#include <control/mpc.hpp>
#include <control/task_config.hpp>
#include <control/tsid.hpp>
#include <cstdio>
#include <fstream>
#include <iiwa14/dynamics.hpp>
#include <initializer_list>
#include <solver/fddp.hpp>
#include <solver/iiwa_robot.hpp>
#include <solver/node.hpp>
#include <control/task_costs.hpp>
#include <task/pick_place.hpp>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sim/robot_sim.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <rt/latency_histogram.hpp>
#include <shell/options.hpp>
#include <shell/parse.hpp>
#include <shell/program_task.hpp>
#include <shell/report_file.hpp>

namespace {

using iiwa14::VectorQ;
using solver::VectorX;

// The TSID gains matched to the N = 1 OCP (see the header comment).
struct Mapping {
  double delta, eps, kp, kd, c, kp_post, kd_post, w_post, w_tau;
  double task_scale;  // w_task = task_scale * w_p
};

Mapping make_mapping(const control::MpcParams& p, double eps) {
  Mapping m{};
  const double d = p.node_dt, d2 = d * d;
  const double qq = p.state_weight * p.q_weight, qv = p.state_weight * p.v_weight;
  m.delta = d;
  m.eps = eps;
  m.kp = 1.0 / (d2 + eps);
  m.kd = (d + eps / d) / (d2 + eps);  // = 1 / delta
  m.c = (0.5 * d2 + eps) / (d2 + eps);
  m.task_scale = d2 * d2 + eps * d2;
  m.w_post = qq * d2 * d2 + qv * d2;
  m.kp_post = qq * d2 / m.w_post;
  m.kd_post = (qq * d2 * d + qv * d) / m.w_post;  // = 1 / delta
  m.w_tau = p.control_weight * d;
  return m;
}

control::TsidParams tsid_params(const Mapping& m, double w_p, const VectorQ& q_ref) {
  control::TsidParams t;
  t.kp_task = m.kp;
  t.kd_task = m.kd;
  t.w_task = m.task_scale * w_p;
  t.kp_post = m.kp_post;
  t.kd_post = m.kd_post;
  t.w_post = m.w_post;
  t.w_tau = m.w_tau;
  t.q_ref = q_ref;
  return t;
}

// The TSID target: a point the caller sets before each tick (the terminal node's target).
class PointTarget final : public task::Task {
 public:
  const char* kind() const noexcept override { return "point"; }
  task::EeObjective objective(double, double) const noexcept override { return {0.0, p_, 0.0}; }
  task::Vector3 target(double) const noexcept override { return p_; }
  task::Checkpoint checkpoint(long i) const noexcept override { return {static_cast<double>(i + 1), p_, 'a'}; }
  double period() const noexcept override { return 0.0; }
  void set(const task::Vector3& p) noexcept { p_ = p; }

 private:
  task::Vector3 p_ = task::Vector3::Zero();
};

// Terminal-node weights of the N = 1 OCP at time t: the weights of [t + delta, t + 2 delta].
task::EeObjective terminal_weights(const task::Task& task, const control::MpcParams& p, double t) {
  return task.objective(t + p.node_dt, p.node_dt);
}

// Full TSID torque at (q, v) for target p* (optionally with the Jdot term scaled to c).
VectorQ tsid_torque(const Mapping& m, const task::Task& task, const control::MpcParams& p, double t, const VectorQ& q,
                    const VectorQ& v, bool scale_jdot) {
  const task::EeObjective w = terminal_weights(task, p, t);
  Eigen::Vector3d target = w.target;
  if (scale_jdot) {
    Eigen::Vector3d pdot;
    iiwa14::Matrix3Q dq, dv;
    iiwa14::ee_velocity_derivatives(q, v, pdot, dq, dv);
    target += (1.0 - m.c) * (dq * v) / m.kp;
  }
  auto point = std::make_shared<PointTarget>();
  point->set(target);
  control::TsidController ctrl(tsid_params(m, w.position_weight, p.q_ref), point, solver::iiwa14_robot());
  VectorQ tau_cmd;
  ctrl.tick(t, control::JointState{q, v}, tau_cmd);
  return ctrl.last_torque();
}

struct StateRow {
  double t;
  VectorQ q, v;
};

// Reads t, q1..q7, v1..v7 from an iiwa-sim CSV (columns found by name).
std::vector<StateRow> read_states(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
  }
  auto col = [&](const std::string& name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    if (it == cols.end()) throw std::runtime_error(path + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - cols.begin());
  };
  const std::size_t it = col("t");
  std::size_t iq[7], iv[7];
  for (int j = 0; j < 7; ++j) {
    iq[j] = col("q" + std::to_string(j + 1));
    iv[j] = col("v" + std::to_string(j + 1));
  }
  std::vector<StateRow> rows;
  std::vector<double> vals;
  while (std::getline(f, line)) {
    vals.clear();
    std::stringstream ss(line);
    std::string c;
    for (double v = 0; std::getline(ss, c, ',');) {
      if (!shell::parse_number(c, v)) throw std::runtime_error(path + ": not a number: '" + c + "'");
      vals.push_back(v);
    }
    if (vals.size() < cols.size()) continue;
    StateRow r;
    r.t = vals[it];
    for (int j = 0; j < 7; ++j) {
      r.q(j) = vals[iq[j]];
      r.v(j) = vals[iv[j]];
    }
    rows.push_back(r);
  }
  return rows;
}

// The nearest-rank q-quantile (rt's definition, rt/latency_histogram.hpp: percentile_rank).
double quantile(std::vector<double> s, double q) {
  if (s.empty()) return std::nan("");
  std::sort(s.begin(), s.end());
  return s[rt::percentile_rank(q, s.size()) - 1];
}

nlohmann::json stats(const std::vector<double>& s) {
  if (s.empty()) return {{"n", 0}};
  return {{"n", s.size()}, {"median", quantile(s, 0.5)}, {"p90", quantile(s, 0.9)}, {"max", quantile(s, 1.0)}};
}

// (1) Torque comparison along sampled states.

// The N = 1 OCP of the task (its first state as x0), solved to convergence: the options used.
solver::SolverOptions init_one_node_ocp(solver::FddpSolver& solver, const control::MpcParams& p, const StateRow& first) {
  using namespace solver;
  OcpProblem ocp;
  ocp.N = 1;
  ocp.dt = p.node_dt;
  ocp.x0 << first.q, first.v;
  NodeCosts run = control::mpc_running_costs(p), term = run;
  term.control_weight = 0.0;
  ocp.set_costs(run, term);
  SolverOptions opt;
  opt.max_iterations = 200;
  opt.stop_threshold = 1e-12;
  if (solver.init(ocp, opt) != Status::Ok) throw std::runtime_error("N = 1 OCP: solver init failed");
  return opt;
}

// One sampled state: the OCP's and the matched TSID's torques and how far apart they are.
struct Sample {
  double t = 0.0;
  solver::Status status = solver::Status::Ok;
  int iterations = 0;
  VectorQ q, tau_ocp, tau_t, tau_c;
  VectorX x1;
  bool barrier_active = false;  // x1 at or beyond a position or velocity limit
  double du = 0.0;              // |tau_ocp - g(q)|
  double diff = 0.0, diff_c = 0.0, jdot_part = 0.0, jdotv = 0.0;
};

Sample evaluate(solver::FddpSolver& solver, int max_iterations, const control::TaskConfig& task, const Mapping& m,
                const control::MpcParams& p, const StateRow& r) {
  using namespace solver;
  const Iiwa14Limits& lim = iiwa14_limits();
  Sample s;
  s.t = r.t;
  s.q = r.q;
  VectorX x0;
  x0 << r.q, r.v;
  solver.set_x0(x0);
  solver.set_quasi_static_guess();
  control::set_task_costs(solver, *task.task, r.t);
  s.status = solver.solve(max_iterations);
  s.iterations = solver.info().iterations;
  // The policy at x0 (the trajectory starts at x0 once feasible).
  s.tau_ocp = solver.us()[0];
  s.x1 = solver.xs()[1];
  for (int j = 0; j < 7; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    if (s.x1(j) <= lim.q_lower[jj] || s.x1(j) >= lim.q_upper[jj] || std::abs(s.x1(7 + j)) >= lim.v_max[jj])
      s.barrier_active = true;
  }
  s.tau_t = tsid_torque(m, *task.task, p, r.t, r.q, r.v, false);
  s.tau_c = tsid_torque(m, *task.task, p, r.t, r.q, r.v, true);
  VectorQ g;
  iiwa14::gravity(r.q, g);
  Eigen::Vector3d pdot;
  iiwa14::Matrix3Q dq, dv;
  iiwa14::ee_velocity_derivatives(r.q, r.v, pdot, dq, dv);
  s.du = (s.tau_ocp - g).norm();
  s.diff = (s.tau_ocp - s.tau_t).norm();
  s.diff_c = (s.tau_ocp - s.tau_c).norm();
  s.jdot_part = (s.tau_t - s.tau_c).norm();  // what the 1 - c Jdot mismatch alone changes
  s.jdotv = (dq * r.v).norm();
  return s;
}

void write_sample_header(std::ofstream& f) {
  f << "t,position_weight,w_task,converged,iterations,du_norm,jdotv_norm,diff_abs,diff_rel,diffc_abs,diffc_rel,"
       "jdot_part_abs,barrier_active,step_q";
  for (const char* n : {"tau_ocp", "tau_tsid", "tau_tsidc"})
    for (int j = 1; j <= 7; ++j) f << ',' << n << j;
  f << '\n';
}

void write_sample(std::ofstream& f, const Sample& s, const task::EeObjective& w, const Mapping& m, double rel_floor_nm) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4f", s.t);
  f << buf;
  auto num = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    f << ',' << buf;
  };
  num(w.position_weight);
  num(m.task_scale * w.position_weight);
  f << ',' << (s.status == solver::Status::Converged ? 1 : 0) << ',' << s.iterations;
  num(s.du);
  num(s.jdotv);
  num(s.diff);
  num(s.diff / std::max(s.du, rel_floor_nm));
  num(s.diff_c);
  num(s.diff_c / std::max(s.du, rel_floor_nm));
  num(s.jdot_part);
  f << ',' << (s.barrier_active ? 1 : 0);
  num((s.x1.head<7>() - s.q).norm());
  for (const VectorQ* v : {&s.tau_ocp, &s.tau_t, &s.tau_c})
    for (int j = 0; j < 7; ++j) num((*v)(j));
  f << '\n';
}

// The distributions of the differences over the samples.
struct Differences {
  explicit Differences(double floor_nm) : rel_floor_nm(floor_nm) {}
  double rel_floor_nm;
  std::vector<double> rel, rel_c, abs_d, abs_c, jd_part, du, rel_nb, abs_nb;
  int not_converged = 0, barrier = 0, n = 0;

  void add(const Sample& s) {
    if (s.status != solver::Status::Converged) ++not_converged;
    barrier += s.barrier_active ? 1 : 0;
    abs_d.push_back(s.diff);
    abs_c.push_back(s.diff_c);
    jd_part.push_back(s.jdot_part);
    du.push_back(s.du);
    if (!s.barrier_active) abs_nb.push_back(s.diff);
    if (s.du >= rel_floor_nm && !s.barrier_active) rel_nb.push_back(s.diff / s.du);
    if (s.du >= rel_floor_nm) {
      rel.push_back(s.diff / s.du);
      rel_c.push_back(s.diff_c / s.du);
    }
    ++n;
  }

  nlohmann::json summary() const {
    nlohmann::json j;
    j["samples"] = n;
    j["not_converged"] = not_converged;
    j["barrier_active_samples"] = barrier;
    j["relative_floor_nm"] = rel_floor_nm;
    j["relative_diff"] = stats(rel);
    j["relative_diff_jdot_scaled"] = stats(rel_c);
    j["abs_diff_nm"] = stats(abs_d);
    j["relative_diff_barrier_inactive"] = stats(rel_nb);
    j["abs_diff_barrier_inactive_nm"] = stats(abs_nb);
    j["abs_diff_jdot_scaled_nm"] = stats(abs_c);
    j["jdot_part_nm"] = stats(jd_part);
    j["ocp_torque_minus_gravity_nm"] = stats(du);
    return j;
  }
};

nlohmann::json compare(const control::TaskConfig& task, const Mapping& m, const std::vector<StateRow>& rows, int stride,
                       double rel_floor_nm, const std::string& csv_out) {
  control::MpcParams p = task.mpc;
  p.horizon = 1;
  solver::FddpSolver solver(solver::iiwa14_robot());
  const solver::SolverOptions opt = init_one_node_ocp(solver, p, rows.front());

  std::ofstream f;
  if (!csv_out.empty()) {
    f.open(csv_out);
    if (!f) throw std::runtime_error("cannot write " + csv_out);
    write_sample_header(f);
  }
  Differences d(rel_floor_nm);
  for (std::size_t i = 0; i < rows.size(); i += static_cast<std::size_t>(std::max(stride, 1))) {
    const Sample s = evaluate(solver, opt.max_iterations, task, m, p, rows[i]);
    d.add(s);
    if (f.is_open()) write_sample(f, s, terminal_weights(*task.task, p, s.t), m, rel_floor_nm);
  }
  return d.summary();
}

// (2) Matched TSID in closed loop with time-varying gains: a controller whose TSID gains and target
// are those of the N = 1 OCP's terminal node at every tick, run and scored by closed_loop::run (the
// product's cycle, guard included) like every other controller.
class MatchedTsid final : public control::Controller {
 public:
  MatchedTsid(const Mapping& m, const control::TaskConfig& task) : m_(m), p_(task.mpc), task_(task.task) {}
  const char* name() const noexcept override { return "tsid_matched"; }
  bool init(const control::JointState& x0) override { return x0.q.allFinite() && x0.v.allFinite(); }
  control::TickStatus feedback(double t, const control::JointState& x, control::Command& cmd) noexcept override {
    const task::EeObjective wt = terminal_weights(*task_, p_, t);
    target_->set(wt.target);
    control::TsidController ctrl(tsid_params(m_, wt.position_weight, p_.q_ref), target_, solver::iiwa14_robot());
    return ctrl.feedback(t, x, cmd);
  }

 private:
  Mapping m_;
  control::MpcParams p_;
  std::shared_ptr<const task::Task> task_;
  std::shared_ptr<PointTarget> target_ = std::make_shared<PointTarget>();
};

nlohmann::json tsid_loop(const shell::ProgramTask& task, const Mapping& m, double duration, const std::string& csv_out) {
  MatchedTsid ctrl(m, task.task);
  closed_loop::RunOptions o;
  o.controller = "tsid";
  o.controller_instance = &ctrl;
  o.duration_s = duration;
  o.keep_log = true;
  const closed_loop::RunResult r = closed_loop::run(task, o);
  if (r.outcome == closed_loop::Outcome::Error) throw std::runtime_error("TSID loop: " + r.error);
  std::string error;
  if (!shell::write_text_file(csv_out, closed_loop::log_csv(r), error)) throw std::runtime_error(error);
  nlohmann::json arrivals = nlohmann::json::array();
  for (const auto& a : r.arrivals)
    arrivals.push_back({{"t", a.t}, {"target", std::string(1, a.target)}, {"ee_error_mm", a.ee_error_mm}});
  return {{"running_cost", r.running_cost}, {"arrivals", arrivals}, {"fallback_ticks", r.fallback_ticks},
          {"guard_trips", r.guard_trips}, {"guard_limited_cycles", r.guard_limited}, {"duration_s", duration}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"N = 1 OCP vs the matched TSID controller (Kleff et al., Appendix)"};
  std::string config, states, samples_csv, json_path, loop_csv;
  std::vector<std::string> sets;
  int stride = 20;
  double rel_floor = 1.0, duration = -1;
  app.add_option("--config", config, "task YAML file (default: the built-in robot/tasks/pick_place.yaml)");
  app.add_option("--set", sets, "override a config key (repeatable)");
  app.add_option("--states", states, "iiwa-sim CSV whose states are sampled")->required();
  app.add_option("--stride", stride, "sample every STRIDE-th row")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--rel-floor", rel_floor, "relative differences only where |tau_ocp - g| >= this (Nm)")
      ->capture_default_str();
  app.add_option("--samples-csv", samples_csv, "per-sample CSV output");
  app.add_option("--tsid-loop-csv", loop_csv, "also run the matched TSID in closed loop (time-varying gains), CSV here");
  app.add_option("--duration", duration, "closed-loop duration (default: the config's duration_s)");
  app.add_option("--json", json_path, "JSON summary output (default: stdout)");
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  try {
    const shell::ProgramTask pt = shell::load_program_task(config, sets);
    const control::TaskConfig& task = pt.task;
    const auto* pick_place = dynamic_cast<const task::PickPlaceTask*>(task.task.get());
    if (pick_place == nullptr) throw std::runtime_error(task.source + ": the Appendix's mapping is for the pick_place task");
    const Mapping m = make_mapping(task.mpc, pick_place->params().epsilon);
    nlohmann::json j;
    j["config"] = task.source;
    j["mapping"] = {{"delta", m.delta},        {"epsilon", m.eps},        {"kp_task", m.kp},
                    {"kd_task", m.kd},         {"w_task_over_w_p", m.task_scale},
                    {"jdot_coefficient_c", m.c}, {"kp_post", m.kp_post},  {"kd_post", m.kd_post},
                    {"w_post", m.w_post},      {"w_tau", m.w_tau}};
    const std::vector<StateRow> rows = read_states(states);
    if (rows.empty()) throw std::runtime_error(states + ": no rows");
    j["states"] = states;
    j["stride"] = stride;
    j["compare"] = compare(task, m, rows, stride, rel_floor, samples_csv);
    if (!loop_csv.empty()) j["tsid_loop"] = tsid_loop(pt, m, duration > 0 ? duration : task.duration_s, loop_csv);
    return shell::code(shell::write_report("iiwa-tsid-vs-ocp", json_path.empty() ? "-" : json_path, j));
  } catch (const std::exception& e) {
    std::cerr << "iiwa-tsid-vs-ocp: " << e.what() << "\n";
    return shell::code(shell::ExitCode::BadUsage);
  }
}
