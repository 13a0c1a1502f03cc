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

template <class F>
void run(benchmark::State& st, F f) {
  const auto& s = states();
  size_t i = 0;
  for (auto _ : st) {
    f(s[i]);
    i = (i + 1) % s.size();
  }
}

void ee_placement(benchmark::State& st) {
  Placement p;
  run(st, [&](const State& x) {
    iiwa14::ee_placement(x.q, p);
    benchmark::DoNotOptimize(p);
  });
}
void ee_jacobian(benchmark::State& st) {
  Placement p;
  Matrix6Q J;
  run(st, [&](const State& x) {
    iiwa14::ee_jacobian(x.q, p, J);
    benchmark::DoNotOptimize(J);
  });
}
void ee_velocity_derivatives(benchmark::State& st) {
  Eigen::Vector3d vel;
  Matrix3Q dq, dv;
  run(st, [&](const State& x) {
    iiwa14::ee_velocity_derivatives(x.q, x.v, vel, dq, dv);
    benchmark::DoNotOptimize(dq);
  });
}
void rnea(benchmark::State& st) {
  VectorQ tau;
  run(st, [&](const State& x) {
    iiwa14::rnea(x.q, x.v, x.a, tau);
    benchmark::DoNotOptimize(tau);
  });
}
void gravity(benchmark::State& st) {
  VectorQ g;
  run(st, [&](const State& x) {
    iiwa14::gravity(x.q, g);
    benchmark::DoNotOptimize(g);
  });
}
void nle(benchmark::State& st) {
  VectorQ n;
  run(st, [&](const State& x) {
    iiwa14::nle(x.q, x.v, n);
    benchmark::DoNotOptimize(n);
  });
}
void crba(benchmark::State& st) {
  MatrixQ M;
  run(st, [&](const State& x) {
    iiwa14::crba(x.q, M);
    benchmark::DoNotOptimize(M);
  });
}
void minv(benchmark::State& st) {
  MatrixQ Mi;
  run(st, [&](const State& x) {
    iiwa14::minv(x.q, Mi);
    benchmark::DoNotOptimize(Mi);
  });
}
void aba(benchmark::State& st) {
  VectorQ ddq;
  run(st, [&](const State& x) {
    iiwa14::aba(x.q, x.v, x.tau, ddq);
    benchmark::DoNotOptimize(ddq);
  });
}
void rnea_derivatives(benchmark::State& st) {
  MatrixQ dq, dv;
  run(st, [&](const State& x) {
    iiwa14::rnea_derivatives(x.q, x.v, x.a, dq, dv);
    benchmark::DoNotOptimize(dq);
  });
}
void gravity_derivatives(benchmark::State& st) {
  VectorQ g;
  MatrixQ dg;
  run(st, [&](const State& x) {
    iiwa14::gravity_derivatives(x.q, g, dg);
    benchmark::DoNotOptimize(dg);
  });
}
void aba_derivatives(benchmark::State& st) {
  VectorQ ddq;
  MatrixQ dq, dv, Mi;
  run(st, [&](const State& x) {
    iiwa14::aba_derivatives(x.q, x.v, x.tau, ddq, dq, dv, Mi);
    benchmark::DoNotOptimize(dq);
  });
}

void node_pass(benchmark::State& st) {
  NodeData d;
  run(st, [&](const State& x) {
    iiwa14::node_derivatives(x.q, x.v, x.tau, d);
    benchmark::DoNotOptimize(d);
  });
}
void node_pass_separate(benchmark::State& st) {
  NodeData d;
  run(st, [&](const State& x) {
    iiwa14::aba_derivatives(x.q, x.v, x.tau, d.ddq, d.dddq_dq, d.dddq_dv, d.Minv);
    iiwa14::gravity_derivatives(x.q, d.g, d.dg_dq);
    iiwa14::ee_jacobian(x.q, d.ee, d.ee_jacobian);
    iiwa14::ee_velocity_derivatives(x.q, x.v, d.ee_linear_velocity, d.ee_dvel_dq, d.ee_dvel_dv);
    benchmark::DoNotOptimize(d);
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
