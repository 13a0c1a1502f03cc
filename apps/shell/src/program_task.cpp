#include "shell/program_task.hpp"

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "shell/task_file.hpp"

namespace shell {

namespace {

template <int N>
generic::SimTask<N> read_sim(task::Section& top, double control_period_s) {
  generic::SimTask<N> t;
  t.config.control_dt = control_period_s;
  if (top.has("sim")) {
    task::Section s = top.child("sim");
    sim::generic::SimConfig<N>& c = t.config;
    c.substeps = static_cast<int>(s.integer_or("substeps", 1, 1000, 10));
    c.integrator = s.choice("integrator", {"rk4", "semi_implicit_euler"}, "rk4") == "rk4"
                       ? sim::Integrator::RK4
                       : sim::Integrator::SemiImplicitEuler;
    c.position_noise = s.number_or("position_noise", 0.0, 1.0, 0.0);
    c.encoder_resolution = s.number_or("encoder_resolution", 0.0, 1.0, 0.0);
    t.velocity_cutoff_hz = s.number_or("velocity_cutoff_hz", 0.0, 1e5, 0.0);
    c.velocity_noise = s.number_or("velocity_noise", 0.0, 10.0, 0.0);
    c.command_delay_ticks = static_cast<int>(s.integer_or("command_delay_ticks", 0, 1, 0));
    c.seed = static_cast<std::uint64_t>(s.integer_or("seed", 0, 1L << 62, 1));
    s.finish();
  } else {
    top.skip("sim");
  }
  if (top.has("push")) {
    task::Section p = top.child("push");
    t.has_push = true;
    t.push.start = p.number("start", 0.0, 1e6);
    t.push.duration = p.number("duration", 0.0, 1e3);
    t.push.force = p.vector<3>("force", -1e4, 1e4);
    p.finish();
  } else {
    top.skip("push");
  }
  return t;
}

// A plant key: its value, or the string "preset" for the preset's value (every key is in the task file,
// so that --set plant.KEY=VALUE can replace it).
bool from_preset(task::Section& s, const std::string& k) {
  return !s.has(k) || s.is_word(k, "preset");
}

double plant_number(task::Section& s, const std::string& k, double lo, double hi, double def) {
  if (from_preset(s, k)) {
    s.skip(k);
    return def;
  }
  return s.number(k, lo, hi);
}

template <int N>
sim::generic::JointArray<N> plant_joints(task::Section& s, const std::string& k, double lo, double hi,
                                         const sim::generic::JointArray<N>& def) {
  if (from_preset(s, k)) {
    s.skip(k);
    return def;
  }
  const Eigen::Matrix<double, N, 1> v = s.vector<N>(k, lo, hi);
  sim::generic::JointArray<N> a{};
  for (int j = 0; j < N; ++j) a[static_cast<std::size_t>(j)] = v(j);
  return a;
}

// The plant section: a preset, then each key (sim/plant.hpp). The preset's sensor side (encoder,
// delay, velocity from positions) replaces the sim section's unless the plant key says otherwise.
template <int N>
void read_plant(task::Section& top, double node_dt, const robots::Robot& robot, generic::SimTask<N>& t) {
  if (!top.has("plant")) {
    top.skip("plant");
    return;
  }
  task::Section s = top.child("plant");
  const std::string name = s.choice("preset", {"ideal", "iiwa"}, "ideal");
  if (!robot.has_plant_preset(name))
    s.fail(s.key("preset"), "'" + name + "' is not a preset of " + robot.name + " (use ideal)");
  const sim::generic::PlantPreset<N> p = *sim::generic::plant_preset<N>(name);
  sim::generic::SimConfig<N>& c = t.config;
  c.plant_name = name;
  sim::generic::PlantConfig<N>& a = c.plant;
  a = p.arm;
  a.friction_viscous = plant_joints<N>(s, "friction_viscous", 0.0, 100.0, p.arm.friction_viscous);
  a.friction_coulomb = plant_joints<N>(s, "friction_coulomb", 0.0, 100.0, p.arm.friction_coulomb);
  a.friction_stribeck = plant_joints<N>(s, "friction_stribeck", 0.0, 100.0, p.arm.friction_stribeck);
  a.stribeck_velocity = plant_number(s, "stribeck_velocity", 1e-6, 100.0, p.arm.stribeck_velocity);
  a.coulomb_velocity = plant_number(s, "coulomb_velocity", 1e-6, 100.0, p.arm.coulomb_velocity);
  a.link_inertia_scale = plant_number(s, "link_inertia_scale", 0.1, 10.0, p.arm.link_inertia_scale);
  if (!from_preset(s, "armature")) a.armature = plant_joints<N>(s, "armature", 0.0, 10.0, {});
  else s.skip("armature");
  a.kuka_gravity_scale = plant_number(s, "kuka_gravity_scale", 0.0, 2.0, p.arm.kuka_gravity_scale);
  a.torque_noise = plant_number(s, "torque_noise", 0.0, 100.0, p.arm.torque_noise);
  a.torque_offset = plant_joints<N>(s, "torque_offset", -100.0, 100.0, p.arm.torque_offset);
  if (name != "ideal") {
    c.encoder_resolution = p.encoder_resolution;
    c.command_delay_ticks = p.command_delay_ticks;
    t.velocity_cutoff_hz = p.velocity_cutoff_hz;
  }
  c.encoder_resolution = plant_number(s, "encoder_resolution", 0.0, 1.0, c.encoder_resolution);
  t.velocity_cutoff_hz = plant_number(s, "velocity_cutoff_hz", 0.0, 1e5, t.velocity_cutoff_hz);
  const double delay = plant_number(s, "delay_ticks", 0.0, sim::kMaxDelayTicks, c.command_delay_ticks);
  if (delay != std::floor(delay)) s.fail(s.key("delay_ticks"), "must be a whole number of ticks");
  if (delay * c.control_dt > node_dt + 1e-12)
    s.fail(s.key("delay_ticks"), std::to_string(static_cast<int>(delay)) + " ticks (" + std::to_string(delay * c.control_dt) +
                              " s) is longer than the horizon step ocp.node_dt = " + std::to_string(node_dt) + " s");
  c.command_delay_ticks = static_cast<int>(delay);
  s.finish();
}

}  // namespace

namespace generic {

template <int N>
ProgramTask<N> read_program_task(const task::ConfigDocument& doc, const robots::Robot& robot) {
  try {
    task::Section top = doc.top();
    ProgramTask<N> t;
    t.task = control::generic::read_task_config<N>(top, doc.source(), robot);
    t.sim = read_sim<N>(top, t.task.control_period_s);
    t.sim.config.robot = &robot;
    t.sim.config.safety.braking_damping = robot.sim.braking_damping;
    read_plant(top, t.task.mpc.node_dt, robot, t.sim);
    top.finish();
    return t;
  } catch (const YAML::Exception& e) {
    throw task::ConfigError(doc.source() + ": " + e.what());
  }
}

template <int N>
ProgramTask<N> load_program_task(const std::string& path, const std::vector<std::string>& overrides,
                                 const robots::Robot& robot) {
  return read_program_task<N>(load_task_document(path, overrides), robot);
}

template <int N>
bool load_task(const std::string& path, const std::vector<std::string>& overrides, const char* program,
               ProgramTask<N>& out, const std::string& robot) {
  try {
    out = load_program_task<N>(path, overrides, robots::get(robot, N));
    return true;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return false;
  }
}

}  // namespace generic

void add_plant_option(CLI::App& app, std::vector<std::string>& sets) {
  app.add_option_function<std::string>(
         "--plant", [&sets](const std::string& name) { sets.push_back("plant.preset=" + name); },
         "the simulated arm: ideal (the controller's model) or iiwa (friction, inertia error, KUKA's gravity model, "
         "sensors, one-cycle delay; sim/README.md); same as --set plant.preset=NAME")
      ->check(CLI::IsMember(sim::plant_preset_names()));
}

namespace generic {

template <int N>
nlohmann::json plant_report(const sim::generic::SimConfig<N>& c, double velocity_cutoff_hz) {
  const sim::generic::PlantConfig<N>& a = c.plant;
  nlohmann::json j;
  j["preset"] = c.plant_name;
  j["seed"] = c.seed;
  j["friction_viscous"] = a.friction_viscous;
  j["friction_coulomb"] = a.friction_coulomb;
  j["friction_stribeck"] = a.friction_stribeck;
  j["link_inertia_scale"] = a.link_inertia_scale;
  j["armature"] = a.armature ? nlohmann::json(*a.armature) : nlohmann::json("model");
  j["kuka_gravity_scale"] = a.kuka_gravity_scale;
  j["torque_noise"] = a.torque_noise;
  j["torque_offset"] = a.torque_offset;
  j["position_noise"] = c.position_noise;
  j["encoder_resolution"] = c.encoder_resolution;
  j["velocity_cutoff_hz"] = velocity_cutoff_hz;
  j["delay_ticks"] = c.command_delay_ticks;
  return j;
}

template <int N>
bool set_control_period(ProgramTask<N>& t, double period_s) noexcept {
  if (!control::set_control_period(t.task, period_s)) return false;
  t.sim.config.control_dt = period_s;
  return true;
}

#define SHELL_PROGRAM_TASK(n)                                                                                     \
  template ProgramTask<n> read_program_task<n>(const task::ConfigDocument&, const robots::Robot&);               \
  template ProgramTask<n> load_program_task<n>(const std::string&, const std::vector<std::string>&,             \
                                               const robots::Robot&);                                           \
  template bool load_task<n>(const std::string&, const std::vector<std::string>&, const char*, ProgramTask<n>&, \
                             const std::string&);                                                               \
  template nlohmann::json plant_report<n>(const sim::generic::SimConfig<n>&, double);                           \
  template bool set_control_period<n>(ProgramTask<n>&, double) noexcept;
SOLVER_JOINT_COUNTS(SHELL_PROGRAM_TASK)
#undef SHELL_PROGRAM_TASK

}  // namespace generic

}  // namespace shell
