// Passes shared by several algorithm files.
#include <algorithm>

#include "emitters.hpp"

namespace codegen::passes {

void begin_algorithm_file(CodeWriter& w, const EmitContext& ctx, const std::string& what) {
  w.line(banner(ctx, what));
  w.line("#include \"model_detail.hpp\"");
  w.line();
  w.open("namespace " + ctx.ns);
  w.line();
}

void end_algorithm_file(CodeWriter& w, const EmitContext& ctx) { w.close("}  // namespace " + ctx.ns); }

void velocities(CodeWriter& w, const KinematicTree& t, const std::vector<int>& only) {
  for (int i = 0; i < t.size(); ++i) {
    if (!only.empty() && std::find(only.begin(), only.end(), i) == only.end()) continue;
    const std::string I = idx(i);
    const int p = t.bodies[static_cast<size_t>(i)].parent;
    w.line("vel[" + I + "] = " + (p >= 0 ? "vel[" + idx(p) + "] + " : std::string()) + "k.s[" + I + "] * v[" + I + "];");
  }
}

void composite_sums(CodeWriter& w, const KinematicTree& t, const std::vector<std::string>& arrays) {
  for (int i = t.size() - 1; i >= 0; --i) {
    const int p = t.bodies[static_cast<size_t>(i)].parent;
    if (p < 0) continue;
    std::string l;
    for (const auto& a : arrays) l += (l.empty() ? "" : " ") + a + "[" + idx(p) + "] += " + a + "[" + idx(i) + "];";
    w.line(l);
  }
}

void world_inertias(CodeWriter& w) {
  w.line("rbd::Inertia Y[kNumBodies];");
  w.line("detail::world_inertias(k, Y);");
}

}  // namespace codegen::passes
