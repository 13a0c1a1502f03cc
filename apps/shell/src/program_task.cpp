#include "shell/program_task.hpp"

#include <iostream>

#include "shell/task_file.hpp"

namespace shell {

namespace {

SimTask read_sim(task::Section& top, double control_period_s) {
  SimTask t;
  t.config.control_dt = control_period_s;
  if (top.has("sim")) {
    task::Section s = top.child("sim");
    sim::SimConfig& c = t.config;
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

}  // namespace

ProgramTask read_program_task(const task::ConfigDocument& doc) {
  try {
    task::Section top = doc.top();
    ProgramTask t;
    t.task = control::read_task_config(top, doc.source());
    t.sim = read_sim(top, t.task.control_period_s);
    top.finish();
    return t;
  } catch (const YAML::Exception& e) {
    throw task::ConfigError(doc.source() + ": " + e.what());
  }
}

ProgramTask load_program_task(const std::string& path, const std::vector<std::string>& overrides) {
  return read_program_task(load_task_document(path, overrides));
}

bool load_task(const std::string& path, const std::vector<std::string>& overrides, const char* program,
               ProgramTask& out) {
  try {
    out = load_program_task(path, overrides);
    return true;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return false;
  }
}

bool set_control_period(ProgramTask& t, double period_s) noexcept {
  if (!control::set_control_period(t.task, period_s)) return false;
  t.sim.config.control_dt = period_s;
  return true;
}

}  // namespace shell
