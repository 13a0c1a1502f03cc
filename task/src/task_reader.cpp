#include "task/task_reader.hpp"

#include <stdexcept>

#include "task/pick_place.hpp"
#include "task/reach.hpp"

namespace task {

namespace {

void check_reachable(Section& s, const char* key, const Vector3& p, const Reachability& reachable) {
  if (const std::string why = reachable ? reachable(p) : std::string(); !why.empty()) s.fail(s.key(key), why);
}

std::shared_ptr<const Task> read_pick_place(Section& s, const Reachability& reachable) {
  PickPlaceParams pp;
  pp.target_a = s.vector<3>("target_a", -10, 10);
  pp.target_b = s.vector<3>("target_b", -10, 10);
  check_reachable(s, "target_a", pp.target_a, reachable);
  check_reachable(s, "target_b", pp.target_b, reachable);
  pp.cycle_period = s.number("cycle_period", 1e-2, 1e4);
  pp.alpha = s.number("alpha", 1e-6, 1e3);
  pp.beta = s.number("beta", 0.0, 1e4);
  pp.epsilon = s.number("epsilon", 0.0, 1e6);
  pp.weight_scale = s.number("weight_scale", 0.0, 1e12);
  return std::make_shared<const PickPlaceTask>(pp);
}

std::shared_ptr<const Task> read_reach(Section& s, const Reachability& reachable) {
  ReachParams rp;
  rp.target = s.vector<3>("target", -10, 10);
  check_reachable(s, "target", rp.target, reachable);
  rp.weight = s.number("weight", 0.0, 1e12);
  rp.epsilon = s.number_or("epsilon", 0.0, 1e6, rp.epsilon);
  rp.checkpoint_period = s.number_or("checkpoint_period", 1e-2, 1e4, rp.checkpoint_period);
  return std::make_shared<const ReachTask>(rp);
}

using Reader = std::shared_ptr<const Task> (*)(Section&, const Reachability&);
struct TaskKind {
  const char* name;
  Reader read;
};
// The task kinds a task file may name.
constexpr TaskKind kKinds[] = {
    {"pick_place", &read_pick_place},
    {"reach", &read_reach},
};

}  // namespace

std::shared_ptr<const Task> read_task(Section& top, const Reachability& reachable) {
  Section s = top.child("task");
  std::set<std::string> names;
  for (const TaskKind& k : kKinds) names.insert(k.name);
  const std::string kind = s.choice("kind", names, kKinds[0].name);
  for (const TaskKind& k : kKinds)
    if (kind == k.name) {
      std::shared_ptr<const Task> t = k.read(s, reachable);
      s.finish();
      return t;
    }
  throw std::logic_error("task kind '" + kind + "' has no reader");
}

}  // namespace task
