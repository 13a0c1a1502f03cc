// Benchmarks of the generated iiwa14 dynamics, one per routine, over a fixed set of random
// states (the same seed every run). The Pinocchio 3.7 anchors measured side by side on this machine
// kind are in bench/anchors.json (from ../shared/PERFORMANCE.md; make bench-summary). node_pass is the fused per-node routine of the OCP (node_derivatives:
// what aba_derivatives, gravity_derivatives, ee_jacobian and ee_velocity_derivatives give, from one
// kinematic pass); node_pass_separate computes the same with those four calls.
#include <benchmark/benchmark.h>

#include <iiwa14/dynamics.hpp>
#include <random>
#include <vector>

namespace {

using namespace iiwa14;

struct State {
  VectorQ q, v, a, tau;
};

const std::vector<State>& states() {
  static const std::vector<State> s = [] {
    std::mt19937_64 rng(20210530);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<State> out(64);
    for (auto& x : out) {
      for (int i = 0; i < kNv; ++i) {
        x.q[i] = 0.5 * (kLowerPositionLimit[static_cast<size_t>(i)] + kUpperPositionLimit[static_cast<size_t>(i)]) +
                 0.5 * (kUpperPositionLimit[static_cast<size_t>(i)] - kLowerPositionLimit[static_cast<size_t>(i)]) * u(rng);
        x.v[i] = 2.0 * u(rng);
        x.a[i] = 5.0 * u(rng);
        x.tau[i] = 50.0 * u(rng);
      }
    }
    return out;
  }();
  return s;
}

// Times f(state, out) over the states, one state per iteration; out stays observable after each call.
template <class Out, class F>
void time_calls(benchmark::State& st, F f) {
  Out out;
  const auto& s = states();
  size_t i = 0;
  for (auto _ : st) {
    f(s[i], out);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % s.size();
  }
}

// The outputs of the routines with more than one.
struct JacobianOut {
  Placement p;
  Matrix6Q J;
};
struct VelocityOut {
  Eigen::Vector3d vel;
  Matrix3Q dq, dv;
};
struct PartialsOut {
  MatrixQ dq, dv;
};
struct GravityOut {
  VectorQ g;
  MatrixQ dg;
};
struct AbaOut {
  VectorQ ddq;
  MatrixQ dq, dv, Mi;
};

using X = const State&;
void ee_placement(benchmark::State& st) {
  time_calls<Placement>(st, [](X x, Placement& p) { iiwa14::ee_placement(x.q, p); });
}
void ee_jacobian(benchmark::State& st) {
  time_calls<JacobianOut>(st, [](X x, JacobianOut& o) { iiwa14::ee_jacobian(x.q, o.p, o.J); });
}
void ee_velocity_derivatives(benchmark::State& st) {
  time_calls<VelocityOut>(st, [](X x, VelocityOut& o) { iiwa14::ee_velocity_derivatives(x.q, x.v, o.vel, o.dq, o.dv); });
}
void rnea(benchmark::State& st) { time_calls<VectorQ>(st, [](X x, VectorQ& tau) { iiwa14::rnea(x.q, x.v, x.a, tau); }); }
void gravity(benchmark::State& st) { time_calls<VectorQ>(st, [](X x, VectorQ& g) { iiwa14::gravity(x.q, g); }); }
void nle(benchmark::State& st) { time_calls<VectorQ>(st, [](X x, VectorQ& n) { iiwa14::nle(x.q, x.v, n); }); }
void crba(benchmark::State& st) { time_calls<MatrixQ>(st, [](X x, MatrixQ& M) { iiwa14::crba(x.q, M); }); }
void minv(benchmark::State& st) { time_calls<MatrixQ>(st, [](X x, MatrixQ& Mi) { iiwa14::minv(x.q, Mi); }); }
void aba(benchmark::State& st) { time_calls<VectorQ>(st, [](X x, VectorQ& ddq) { iiwa14::aba(x.q, x.v, x.tau, ddq); }); }
void rnea_derivatives(benchmark::State& st) {
  time_calls<PartialsOut>(st, [](X x, PartialsOut& o) { iiwa14::rnea_derivatives(x.q, x.v, x.a, o.dq, o.dv); });
}
void gravity_derivatives(benchmark::State& st) {
  time_calls<GravityOut>(st, [](X x, GravityOut& o) { iiwa14::gravity_derivatives(x.q, o.g, o.dg); });
}
void aba_derivatives(benchmark::State& st) {
  time_calls<AbaOut>(st, [](X x, AbaOut& o) { iiwa14::aba_derivatives(x.q, x.v, x.tau, o.ddq, o.dq, o.dv, o.Mi); });
}

void node_pass(benchmark::State& st) {
  time_calls<NodeData>(st, [](X x, NodeData& d) { iiwa14::node_derivatives(x.q, x.v, x.tau, d); });
}
void node_pass_separate(benchmark::State& st) {
  time_calls<NodeData>(st, [](X x, NodeData& d) {
    iiwa14::aba_derivatives(x.q, x.v, x.tau, d.ddq, d.dddq_dq, d.dddq_dv, d.Minv);
    iiwa14::gravity_derivatives(x.q, d.g, d.dg_dq);
    iiwa14::ee_jacobian(x.q, d.ee, d.ee_jacobian);
    iiwa14::ee_velocity_derivatives(x.q, x.v, d.ee_linear_velocity, d.ee_dvel_dq, d.ee_dvel_dv);
  });
}

}  // namespace

BENCHMARK(ee_placement);
BENCHMARK(ee_jacobian);
BENCHMARK(ee_velocity_derivatives);
BENCHMARK(rnea);
BENCHMARK(gravity);
BENCHMARK(nle);
BENCHMARK(crba);
BENCHMARK(minv);
BENCHMARK(aba);
BENCHMARK(rnea_derivatives);
BENCHMARK(gravity_derivatives);
BENCHMARK(aba_derivatives);
BENCHMARK(node_pass);
BENCHMARK(node_pass_separate);
