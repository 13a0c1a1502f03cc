// Emits src/node_derivatives.cpp: everything one shooting node of an optimal-control problem needs, from
// one kinematic pass (poses, twists and composite inertias computed once): the forward dynamics and its
// partials with M^-1 (as aba_derivatives), the gravity torques and their Jacobian (as gravity_derivatives,
// here from the composite first moments), and the end-effector placement, Jacobian and linear velocity
// with its partials (as ee_jacobian and ee_velocity_derivatives, lane-wise on the same poses and twists).
#include "emitters.hpp"

namespace codegen {

namespace {

// The gravity and end-effector terms: they read the forward pass alone.
void gravity_and_ee(CodeWriter& w, const KinematicTree& t) {
  w.line("detail::gravity_terms(d, out.g, out.dg_dq);");
  w.line("// end effector: the placement of kinematics.cpp on the same poses, the Jacobian and velocity partials");
  w.line("// from the lanes' joint axes and twists");
  w.line("const detail::Kinematics& k = d.k;");
  passes::ee_frame(w, t, "out.ee");
  if (t.frames[static_cast<size_t>(t.ee_frame)].body >= 0) {
    w.line("detail::ee_terms(d, out.ee.translation, out.ee_jacobian, out.ee_linear_velocity, out.ee_dvel_dq, out.ee_dvel_dv);");
  } else {  // a frame on the base: nothing moves it
    w.line("(void)k;");
    w.line("out.ee_jacobian.setZero();");
    w.line("out.ee_linear_velocity.setZero();");
    w.line("out.ee_dvel_dq.setZero();");
    w.line("out.ee_dvel_dv.setZero();");
  }
}

// The node routine puts d tau/dv, gravity and the end effector right after the factorisation of M at
// every lane width (with four lanes too since M^-1 is in packs: bench/README.md).
void node_body(CodeWriter& w, const EmitContext& ctx) {
  w.line("detail::LanePass d;");
  passes::forward_dynamics_derivatives(w, "out.ddq", "out.dddq_dq", "out.dddq_dv", "out.Minv",
                                       [&](CodeWriter& cw) { gravity_and_ee(cw, ctx.tree); }, true);
}

}  // namespace

std::string emit_node(const EmitContext& ctx) {
  return passes::routine_file(
      ctx, "One shooting node from one kinematic pass: dynamics, gravity and end-effector terms with their derivatives.",
      "lane_passes.hpp",
      "void node_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& tau, const NodeOutputs& out) noexcept",
      [&](CodeWriter& w) { node_body(w, ctx); });
}

}  // namespace codegen
