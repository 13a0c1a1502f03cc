#include "sim/plant.hpp"

#include <cmath>
#include <solver/types.hpp>

namespace sim {

namespace {

// Stürz, Affolter, Smith, "Parameter identification of the KUKA LBR iiwa robot including constraints
// on physical feasibility", IFAC-PapersOnLine 50(1) 6863-6868, 2017, Table 2 (least-squares base
// parameters, LBR iiwa 14 R820, joint torque sensor data): FV1..FV7 and FS1..FS7. No Stribeck term.
constexpr generic::JointArray<7> kStuerzViscous{0.181, 0.356, 0.144, 0.070, 0.040, 0.137, 0.008};
constexpr generic::JointArray<7> kStuerzCoulomb{0.336, 0.161, 0.083, 0.207, 0.085, 0.102, 0.166};

generic::PlantPreset<7> iiwa_preset() {
  using JointArray = generic::JointArray<7>;
  generic::PlantPreset<7> p;
  p.arm.friction_viscous = kStuerzViscous;
  p.arm.friction_coulomb = kStuerzCoulomb;
  p.arm.link_inertia_scale = 1.05;  // assumed model error (sim/README.md)
  p.arm.armature = JointArray{0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1};  // Kleff et al.'s estimate
  p.arm.kuka_gravity_scale = 1.02;  // assumed (sim/README.md)
  p.arm.torque_noise = 0.05;
  p.arm.torque_offset = JointArray{0.1, -0.1, 0.05, -0.05, 0.05, -0.02, 0.02};
  p.encoder_resolution = 2.0 * M_PI / (1 << 19);
  p.command_delay_ticks = 1;      // FRI: the command answers the measurement, applied one cycle later
  p.velocity_cutoff_hz = 200.0;   // the FRI client's estimator default (loop/fri_transport.hpp)
  return p;
}

bool nonnegative(double x) { return x >= 0.0 && std::isfinite(x); }

template <int N>
std::string check_joints(const generic::JointArray<N>& a, const char* name, bool signed_ok) {
  for (int j = 0; j < N; ++j) {
    const double x = a[static_cast<std::size_t>(j)];
    if (!std::isfinite(x) || (!signed_ok && x < 0.0))
      return std::string(name) + "[" + std::to_string(j) + "] must be " + (signed_ok ? "finite" : ">= 0");
  }
  return {};
}

}  // namespace

namespace generic {

template <int N>
bool PlantConfig<N>::has_friction() const noexcept {
  for (int j = 0; j < N; ++j) {
    const auto i = static_cast<std::size_t>(j);
    if (friction_viscous[i] != 0.0 || friction_coulomb[i] != 0.0 || friction_stribeck[i] != 0.0) return true;
  }
  return false;
}

template <int N>
bool PlantConfig<N>::changes_inertia() const noexcept {
  return link_inertia_scale != 1.0 || armature.has_value();
}

template <int N>
std::optional<PlantPreset<N>> plant_preset(const std::string& name) {
  if (name == "ideal") return PlantPreset<N>{};
  if constexpr (N == 7)
    if (name == "iiwa") return iiwa_preset();
  return std::nullopt;
}

template <int N>
std::string validate(const PlantConfig<N>& c) {
  for (const auto& [a, name] : {std::pair{&c.friction_viscous, "friction_viscous"},
                                std::pair{&c.friction_coulomb, "friction_coulomb"},
                                std::pair{&c.friction_stribeck, "friction_stribeck"}})
    if (std::string why = check_joints<N>(*a, name, false); !why.empty()) return why;
  if (!(c.stribeck_velocity > 0.0) || !std::isfinite(c.stribeck_velocity)) return "stribeck_velocity must be > 0";
  if (!(c.coulomb_velocity > 0.0) || !std::isfinite(c.coulomb_velocity)) return "coulomb_velocity must be > 0";
  if (!(c.link_inertia_scale > 0.0) || !std::isfinite(c.link_inertia_scale)) return "link_inertia_scale must be > 0";
  if (c.armature)
    if (std::string why = check_joints<N>(*c.armature, "armature", false); !why.empty()) return why;
  if (!std::isfinite(c.kuka_gravity_scale) || c.kuka_gravity_scale < 0.0) return "kuka_gravity_scale must be >= 0";
  if (!nonnegative(c.torque_noise)) return "torque_noise must be >= 0";
  return check_joints<N>(c.torque_offset, "torque_offset", true);
}

template <int N>
double friction_torque(const PlantConfig<N>& c, int j, double v) noexcept {
  const auto i = static_cast<std::size_t>(j);
  const double r = v / c.stribeck_velocity;
  const double level = c.friction_coulomb[i] + c.friction_stribeck[i] * std::exp(-r * r);
  return -(c.friction_viscous[i] * v + level * std::tanh(v / c.coulomb_velocity));
}

#define SIM_PLANT(n)                                                                  \
  template struct PlantConfig<n>;                                                     \
  template std::optional<PlantPreset<n>> plant_preset<n>(const std::string&);         \
  template std::string validate<n>(const PlantConfig<n>&);                            \
  template double friction_torque<n>(const PlantConfig<n>&, int, double) noexcept;
SOLVER_JOINT_COUNTS(SIM_PLANT)
#undef SIM_PLANT

}  // namespace generic

std::vector<std::string> plant_preset_names() { return {"ideal", "iiwa"}; }

}  // namespace sim
