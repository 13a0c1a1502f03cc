// What makes the simulated arm differ from the controller's model: the real arm's effects, each
// switchable (a zero or unit value turns it off), and their presets.
//   joint friction   tau_f = -(Fv v + (Fc + Fs exp(-(v/vs)^2)) tanh(v/vc))   (Coulomb, viscous, Stribeck;
//                    tanh with the small vc instead of sign(v) keeps the right-hand side Lipschitz)
//   link inertia     every link's inertial parameters (mass, first and second moments) scaled by
//                    link_inertia_scale: M = s (M_urdf - A_urdf) + A, nle = s nle_urdf (exact: the
//                    dynamics are linear in the inertial parameters)
//   rotor inertia    A = armature on diag(M) (the URDF model's: robots::Robot::armature)
//   KUKA's gravity   the robot adds kuka_gravity_scale * g_urdf(q) to every command (its own model)
//   torque sensors   the reported joint torque = applied + torque_offset + N(0, torque_noise^2)
// The sensor side (encoder quantisation, delay, velocity from positions) lives in SimConfig and in the
// program's velocity estimator; a preset sets those too (PlantPreset). Values and sources: sim/README.md.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sim {

namespace generic {

// Per joint of an N-joint arm.
template <int N>
using JointArray = std::array<double, N>;

template <int N>
struct PlantConfig {
  using JointArray = generic::JointArray<N>;
  JointArray friction_viscous{};   // Fv, N m s/rad
  JointArray friction_coulomb{};   // Fc, N m
  JointArray friction_stribeck{};  // Fs, N m: static friction above Coulomb at v = 0
  double stribeck_velocity = 0.1;  // vs, rad/s
  double coulomb_velocity = 0.01;  // vc, rad/s: width of the smoothed sign
  double link_inertia_scale = 1.0; // 1: the URDF's links
  std::optional<JointArray> armature;  // rotor inertia, kg m^2; empty: the model's (robots::Robot::armature)
  double kuka_gravity_scale = 1.0;     // the robot's gravity model relative to the URDF's
  double torque_noise = 0.0;       // N m, standard deviation of the reported joint torques
  JointArray torque_offset{};      // N m, bias of the reported joint torques

  bool has_friction() const noexcept;
  bool changes_inertia() const noexcept;  // link_inertia_scale != 1 or an armature of its own
};

// A preset: the arm and the sensor side that goes with it.
template <int N>
struct PlantPreset {
  PlantConfig<N> arm;
  double encoder_resolution = 0.0;  // rad
  int command_delay_ticks = 0;
  double velocity_cutoff_hz = 0.0;  // > 0: velocity from differentiated positions (the FRI client's)
};

// "ideal" (the controller's own model, nothing added) or "iiwa" (every effect at its documented value;
// a 7-joint preset: empty for another N).
template <int N>
std::optional<PlantPreset<N>> plant_preset(const std::string& name);

// Empty if valid, else the reason naming the field.
template <int N>
std::string validate(const PlantConfig<N>& c);

// Friction torque of joint j at velocity v (opposes the motion).
template <int N>
double friction_torque(const PlantConfig<N>& c, int j, double v) noexcept;

}  // namespace generic

std::vector<std::string> plant_preset_names();

// The 7-joint names.
inline constexpr int kPlantJoints = 7;
using JointArray = generic::JointArray<7>;
using PlantConfig = generic::PlantConfig<7>;
using PlantPreset = generic::PlantPreset<7>;
inline std::optional<PlantPreset> plant_preset(const std::string& name) { return generic::plant_preset<7>(name); }
using generic::friction_torque;
using generic::validate;

}  // namespace sim
