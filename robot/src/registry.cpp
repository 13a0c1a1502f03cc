// The robot registry: one entry per generated robot, built from its generated constants (robot/README.md).
#include "robots/registry.hpp"

#include <algorithm>
#include <iiwa14/dynamics.hpp>
#include <panda/dynamics.hpp>
#include <solver/generated_robot.hpp>
#include <stdexcept>
#include <ur5/dynamics.hpp>

namespace robots {

namespace {

template <class M>
void set_workspace(Robot& r) {
  std::array<typename M::Placement, M::kNumFrames> frames;
  M::link_placements(M::VectorQ::Zero(), frames);
  r.shoulder = frames[static_cast<std::size_t>(M::kJointFrame[1])].translation;
  r.reach = (frames[static_cast<std::size_t>(M::kEeFrame)].translation - r.shoulder).norm();
}

// The entry of the generated robot M; with the adapter if the solver is compiled for M's joint count.
template <class M>
Robot entry(SimSettings sim) {
  Robot r;
  r.name = std::string(M::kName);
  r.dof = M::kNq;
  for (const std::string_view n : M::kJointNames) r.joint_names.emplace_back(n);
  r.ee_frame = std::string(M::kEeFrameName);
  set_workspace<M>(r);
  r.sim = std::move(sim);
  if constexpr (solver::has_solver_size<M>) {
    static const solver::GeneratedRobot<M> model;
    Arm<M::kNq>& a = std::get<Arm<M::kNq>>(r.arms);
    a.model = &model;
    a.limits = solver::generated_limits<M>();
    std::copy(M::kArmature.begin(), M::kArmature.end(), a.armature.begin());
  }
  return r;
}

// The per-robot settings of the simulated arm, with their reasons. I_min: the smallest diagonal entry of
// M(q) (armature included) over 2000 uniform configurations within the limits: iiwa 0.1 kg m^2 (its
// rotors), Panda 6.7e-3 kg m^2 (joint 7: link 7 and the hand; the URDF has no armature), UR5 1.7e-2
// kg m^2 (joint 6: wrist 3's link, ROS-Industrial's inertia; no armature).
//  - braking_damping: the safety stop's -D v is held over a 1 ms tick, so D dt / I_min must stay well
//    below 1 or the stop oscillates: iiwa 50 (0.5), Panda 1 (0.15; the effort limits, 87 / 12 N m,
//    saturate it at speed anyway), UR5 5 (0.29; 150 / 28 N m).
//  - brake_stiffness, brake_damping: the closed holding brake as a discrete PD at 1 ms, K dt^2 / I_min
//    and B dt / I_min small: iiwa 2000 and 20 (0.02 and 0.2), Panda 100 and 1 (0.015 and 0.15), UR5 200
//    and 2 (0.012 and 0.12).
//  - plant_presets: "ideal" (the model itself) for every arm; "iiwa" (friction, inertia error, KUKA's
//    gravity model, sensors; sim/README.md) only for the iiwa, whose measured values it holds.
const std::vector<Robot>& table() {
  static const std::vector<Robot> robots = {
      entry<iiwa14::Model>({50.0, 2000.0, 20.0, {"ideal", "iiwa"}}),
      entry<panda::Model>({1.0, 100.0, 1.0, {"ideal"}}),
      entry<ur5::Model>({5.0, 200.0, 2.0, {"ideal"}}),
  };
  return robots;
}

}  // namespace

bool Robot::has_plant_preset(const std::string& preset) const {
  return std::find(sim.plant_presets.begin(), sim.plant_presets.end(), preset) != sim.plant_presets.end();
}

const std::vector<Robot>& all() { return table(); }

std::string names() {
  std::string s;
  for (const Robot& r : table()) s += (s.empty() ? "" : ", ") + r.name;
  return s;
}

const Robot* find(std::string_view name) {
  for (const Robot& r : table())
    if (r.name == name) return &r;
  return nullptr;
}

const Robot& get(std::string_view name) {
  const Robot* r = find(name);
  if (!r) throw std::invalid_argument("unknown robot '" + std::string(name) + "' (the robots: " + names() + ")");
  if (!r->has_model())
    throw std::invalid_argument("robot '" + r->name + "' has " + std::to_string(r->dof) +
                                " joints; the solver is built for 6 and 7 (solver/types.hpp SOLVER_JOINT_COUNTS)");
  return *r;
}

const Robot& get(std::string_view name, int joints) {
  const Robot& r = get(name);
  if (r.dof != joints)
    throw std::invalid_argument("robot '" + r.name + "' has " + std::to_string(r.dof) + " joints; this program is built for " +
                                std::to_string(joints) + "-joint arms only");
  return r;
}

const Robot& iiwa14() { return get("iiwa14"); }

}  // namespace robots
