// The plant's effects (sim/plant.hpp), each on its own against its formula: friction, link and rotor
// inertia, KUKA's gravity model, torque sensor offset and noise, the delay in ticks, the preset's
// quantisation; the ideal preset is the model bit for bit; bad values are named.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <iiwa14/dynamics.hpp>
#include <sim/plant.hpp>
#include <sim/robot_sim.hpp>

namespace {

using iiwa14::VectorQ;

const VectorQ kQ = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();

sim::SimConfig with_plant(const sim::PlantConfig& p) {
  sim::SimConfig c;
  c.plant = p;
  return c;
}

sim::PlantConfig iiwa_arm() { return sim::plant_preset("iiwa")->arm; }

TEST(Plant, FrictionTorqueIsTheFormula) {
  sim::PlantConfig p;
  p.friction_viscous[2] = 0.3;
  p.friction_coulomb[2] = 0.5;
  p.friction_stribeck[2] = 0.2;
  p.stribeck_velocity = 0.1;
  p.coulomb_velocity = 0.01;
  for (double v : {-1.0, -0.05, -1e-3, 0.0, 2e-3, 0.08, 0.5}) {
    const double expect = -(0.3 * v + (0.5 + 0.2 * std::exp(-(v / 0.1) * (v / 0.1))) * std::tanh(v / 0.01));
    EXPECT_NEAR(sim::friction_torque(p, 2, v), expect, 1e-15) << v;
    EXPECT_LE(sim::friction_torque(p, 2, v) * v, 0.0) << "friction opposes the motion";
  }
  EXPECT_EQ(sim::friction_torque(p, 0, 0.7), 0.0);  // joint 0 has none
}

TEST(Plant, TheIiwaPresetHasTheCitedFriction) {
  const sim::PlantConfig p = iiwa_arm();
  // Stürz et al. 2017, Table 2: FV2 = 0.356 N m s/rad, FS2 = 0.161 N m; at 1 rad/s the friction of A2 is
  // -(0.356 + 0.161 tanh(100)).
  EXPECT_NEAR(sim::friction_torque(p, 1, 1.0), -(0.356 + 0.161), 1e-12);
  EXPECT_NEAR(sim::friction_torque(p, 0, -0.5), 0.181 * 0.5 + 0.336, 1e-12);
}

TEST(Plant, FrictionActsInTheDynamics) {
  // Gravity compensated, no command: the arm coasts; with friction its kinetic energy decays by the
  // friction's power, -v' tau_f(v) >= 0, and it decays more than without.
  sim::PlantConfig p;
  p.friction_viscous.fill(2.0);
  p.friction_coulomb.fill(1.0);
  sim::RobotSim with(with_plant(p)), without(sim::SimConfig{});
  const VectorQ v0 = VectorQ::Constant(0.3);
  with.reset(kQ, v0);
  without.reset(kQ, v0);
  for (int k = 0; k < 50; ++k) {
    with.step(VectorQ::Zero());
    without.step(VectorQ::Zero());
  }
  iiwa14::MatrixQ M;
  iiwa14::crba(with.q(), M);
  const double e_with = 0.5 * with.v().dot(M * with.v());
  iiwa14::crba(without.q(), M);
  const double e_without = 0.5 * without.v().dot(M * without.v());
  EXPECT_LT(e_with, 0.9 * e_without);
}

TEST(Plant, InertiaPathAgreesWithAbaAtTheModelsParameters) {
  sim::PlantConfig p;  // armature given explicitly = the model's: the crba/nle path, same dynamics
  sim::JointArray a{};
  for (int j = 0; j < 7; ++j) a[static_cast<std::size_t>(j)] = iiwa14::kArmature[static_cast<std::size_t>(j)];
  p.armature = a;
  sim::SimConfig cp = with_plant(p), ci;
  cp.gravity_compensation = ci.gravity_compensation = false;
  sim::RobotSim plant(cp), ideal(ci);
  plant.reset(kQ, VectorQ::Constant(0.2));
  ideal.reset(kQ, VectorQ::Constant(0.2));
  const VectorQ cmd = (VectorQ() << 5, -3, 2, 1, 0.5, -0.2, 0.1).finished();
  for (int k = 0; k < 100; ++k) {
    plant.step(cmd);
    ideal.step(cmd);
  }
  EXPECT_LT((plant.q() - ideal.q()).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((plant.v() - ideal.v()).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Plant, LinkInertiaScaleAndRotorInertia) {
  // At rest without gravity compensation and no command: M_p a = -s g, M_p = s (M - A) + A_p.
  sim::PlantConfig p;
  p.link_inertia_scale = 1.2;
  p.armature = sim::JointArray{0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2};
  sim::SimConfig c = with_plant(p);
  c.gravity_compensation = false;
  c.substeps = 1;
  c.integrator = sim::Integrator::SemiImplicitEuler;
  sim::RobotSim s(c);
  s.reset(kQ, VectorQ::Zero());
  s.step(VectorQ::Zero());
  iiwa14::MatrixQ M;
  iiwa14::crba(kQ, M);
  VectorQ g;
  iiwa14::gravity(kQ, g);
  iiwa14::MatrixQ Mp = 1.2 * M;
  for (int j = 0; j < 7; ++j) Mp(j, j) += 0.2 - 1.2 * iiwa14::kArmature[static_cast<std::size_t>(j)];
  const VectorQ a = Mp.llt().solve(-1.2 * g);
  EXPECT_LT((s.v() - c.control_dt * a).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Plant, KukaGravityModelIsItsOwn) {
  sim::PlantConfig p;
  p.kuka_gravity_scale = 1.02;
  sim::RobotSim s(with_plant(p));
  s.reset(kQ, VectorQ::Zero());
  VectorQ g;
  iiwa14::gravity(kQ, g);
  s.step(VectorQ::Zero());
  EXPECT_LT((s.measurement().tau_motor - 1.02 * g).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Plant, TorqueSensorOffsetAndNoiseStatistics) {
  sim::PlantConfig p;
  p.torque_noise = 0.05;
  p.torque_offset = sim::JointArray{0.1, -0.1, 0.05, -0.05, 0.05, -0.02, 0.02};
  sim::SimConfig c = with_plant(p);
  c.seed = 7;
  sim::RobotSim s(c), again(c);
  s.reset(kQ, VectorQ::Zero());
  again.reset(kQ, VectorQ::Zero());
  const int n = 4000;
  VectorQ sum = VectorQ::Zero(), sum2 = VectorQ::Zero();
  for (int k = 0; k < n; ++k) {
    s.step(VectorQ::Zero());
    again.step(VectorQ::Zero());
    EXPECT_EQ(s.measurement().tau_motor, again.measurement().tau_motor);  // one seed, one sequence
    VectorQ g;
    iiwa14::gravity(s.q(), g);
    const VectorQ e = s.measurement().tau_motor - g;
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  for (int j = 0; j < 7; ++j) {
    const double mean = sum[j] / n, var = sum2[j] / n - mean * mean;
    EXPECT_NEAR(mean, p.torque_offset[static_cast<std::size_t>(j)], 4.0 * 0.05 / std::sqrt(n)) << j;
    EXPECT_NEAR(std::sqrt(var), 0.05, 0.05 * 0.05) << j;  // 5 %: ~3.2 standard errors at n = 4000
  }
}

TEST(Plant, CommandDelayInTicks) {
  for (int d : {1, 3, 30}) {
    sim::SimConfig c;
    c.command_delay_ticks = d;
    sim::RobotSim s(c);
    s.reset(kQ, VectorQ::Zero());
    const VectorQ pulse = VectorQ::Constant(1.0);
    for (int k = 0; k <= d + 1; ++k) {
      VectorQ g;
      iiwa14::gravity(s.q(), g);
      s.step(k == 0 ? pulse : VectorQ::Zero());
      const double applied = (s.measurement().tau_motor - g)[0];
      EXPECT_NEAR(applied, k == d ? 1.0 : 0.0, 1e-12) << "delay " << d << " tick " << k;
    }
  }
}

TEST(Plant, IiwaPresetQuantisesThePositions) {
  const sim::PlantPreset p = *sim::plant_preset("iiwa");
  sim::SimConfig c = with_plant(p.arm);
  c.encoder_resolution = p.encoder_resolution;
  sim::RobotSim s(c);
  s.reset(kQ, VectorQ::Constant(0.1));
  for (int k = 0; k < 20; ++k) s.step(VectorQ::Zero());
  for (int j = 0; j < 7; ++j) {
    const double steps = s.measurement().q[j] / p.encoder_resolution;
    EXPECT_NEAR(steps, std::round(steps), 1e-6);
    EXPECT_LE(std::abs(s.measurement().q[j] - s.q()[j]), 0.5 * p.encoder_resolution + 1e-15);
  }
  EXPECT_EQ(p.command_delay_ticks, 1);
  EXPECT_GT(p.velocity_cutoff_hz, 0.0);
}

TEST(Plant, IdealPresetIsTheModelBitForBit) {
  sim::SimConfig a;
  a.position_noise = 1e-4;
  a.velocity_noise = 1e-3;
  sim::SimConfig b = a;
  b.plant = sim::plant_preset("ideal")->arm;
  sim::RobotSim x(a), y(b);
  x.reset(kQ, VectorQ::Constant(0.1));
  y.reset(kQ, VectorQ::Constant(0.1));
  const VectorQ cmd = (VectorQ() << 5, -3, 2, 1, 0.5, -0.2, 0.1).finished();
  for (int k = 0; k < 200; ++k) {
    x.step(cmd);
    y.step(cmd);
  }
  EXPECT_EQ(x.q(), y.q());
  EXPECT_EQ(x.v(), y.v());
  EXPECT_EQ(x.measurement().q, y.measurement().q);
  EXPECT_EQ(x.measurement().tau_motor, y.measurement().tau_motor);
  EXPECT_FALSE(b.plant.has_friction());
  EXPECT_FALSE(b.plant.changes_inertia());
}

TEST(Plant, BadValuesAreNamed) {
  auto why = [](auto edit) {
    sim::SimConfig c;
    edit(c);
    return sim::RobotSim::validate(c);
  };
  EXPECT_EQ(why([](sim::SimConfig& c) { c.plant.friction_viscous[3] = -0.1; }), "plant.friction_viscous[3] must be >= 0");
  EXPECT_EQ(why([](sim::SimConfig& c) { c.plant.friction_coulomb[0] = NAN; }), "plant.friction_coulomb[0] must be >= 0");
  EXPECT_EQ(why([](sim::SimConfig& c) { c.plant.torque_noise = -1; }), "plant.torque_noise must be >= 0");
  EXPECT_EQ(why([](sim::SimConfig& c) { c.plant.link_inertia_scale = 0; }), "plant.link_inertia_scale must be > 0");
  EXPECT_EQ(why([](sim::SimConfig& c) { c.command_delay_ticks = sim::kMaxDelayTicks + 1; }),
            "command_delay_ticks must be in [0, 64]");
  EXPECT_FALSE(sim::plant_preset("franka"));
  EXPECT_TRUE(sim::validate(iiwa_arm()).empty());
}

}  // namespace
