// Emits rnea_derivatives.cpp and aba_derivatives.cpp: analytic partial derivatives of inverse
// and forward dynamics (after Carpentier & Mansard, RSS 2018), in world coordinates.
//
// With world-frame quantities, d/dq_j rotates the subtree of j about the axis s_j. For bodies
// k in that subtree (sd_j = vel_j x s_j, all in Pluecker coordinates at the world origin):
//   d vel_k/dq_j = s_j x vel_k + sd_j,
//   d acc_k/dq_j = s_j x acc_k + sd_j x vel_k + alpha_j,  alpha_j = -(s_j x acc_p(j) + sd_j x vel_p(j)),
//   d f_k/dq_j   = s_j x* f_k + B_k sd_j + Y_k alpha_j,
//   d f_k/dv_j   = B_k s_j + 2 Y_k sd_j,
// where B_k x = x x* (Y_k vel_k) + V_k x and V_k = vel_k x* Y_k - Y_k vel_k x is the inertia's
// time derivative (a rigid-inertia-shaped matrix). Summed over subtrees (Yc, Vc, hc = momentum, F):
//   j supports i:  dtau_i/dq_j = p_i . sd_j + m_i . alpha_j,   dtau_i/dv_j = p_i . s_j + 2 m_i . sd_j,
//                  with m_i = Yc_i s_i and p_i = Bc_i^T s_i = Vc_i s_i - s_i x* hc_i;
//   i strict ancestor of j:  dtau_i/dq_j = s_i . (s_j x* F_j + Bc_j sd_j + Yc_j alpha_j),
//                            dtau_i/dv_j = s_i . (Bc_j s_j + 2 Yc_j sd_j);
//   unrelated branches: 0.   (The terms s_j x* F_i of the first case cancel against d s_i/dq_j.)
#include "emitters.hpp"

namespace codegen {
namespace {

// The lane passes (lane_passes.hpp) compute d tau/dq, d tau/dv as columns of packs; these copy them out.
void store_columns(CodeWriter& w, const std::string& from, const std::string& to) {
  w.line("for (int j = 0; j < kNv; ++j) rbd::lanes::store(&" + to + "(0, j), " + from + "[j], kNv);");
}

}  // namespace

std::string emit_rnea_derivatives(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Analytic derivatives of inverse dynamics (world coordinates).", "lane_passes.hpp");
  w.open("void rnea_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& a, MatrixQ& dtau_dq,\n"
         "                      MatrixQ& dtau_dv) noexcept");
  w.line("detail::LanePass d;");
  w.line("detail::forward_pass(q, v, a, d);");
  w.line("rbd::lanes::Pack dq[kNv][detail::kPacks], dv[kNv][detail::kPacks];");
  w.line("detail::torque_partials(d, true, dq, dv);");
  store_columns(w, "dq", "dtau_dq");
  store_columns(w, "dv", "dtau_dv");
  w.close();
  w.line();
  w.line("// Gravity and its Jacobian from first moments (formulas in the generator's emit_passes.cpp).");
  w.open("void gravity_derivatives(const VectorQ& q, VectorQ& g, MatrixQ& dg_dq) noexcept");
  passes::gravity_moments(w, t, true);
  passes::gravity_jacobian(w, t, "dg_dq");
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

// Forward dynamics derivatives: one forward pass at zero joint acceleration gives the composite
// inertias (hence M), the bias forces (hence nle); ddq = M^-1 (tau - nle); the joint
// accelerations are then added to acc and F (linear in ddq), and
//   d ddq/dq = -M^-1 dtau/dq (q, v, ddq),  d ddq/dv = -M^-1 dtau/dv,  d ddq/dtau = M^-1.
std::string emit_aba_derivatives(const EmitContext& ctx) {
  return passes::routine_file(ctx, "Forward dynamics with its analytic derivatives in one call (what an FDDP node needs).",
                              "lane_passes.hpp",
                              "void aba_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq, MatrixQ& dddq_dq,\n"
                              "                     MatrixQ& dddq_dv, MatrixQ& Minv) noexcept",
                              [&](CodeWriter& w) {
                                w.line("detail::LanePass d;");
                                passes::forward_dynamics_derivatives(w, "ddq", "dddq_dq", "dddq_dv", "Minv", {}, ctx.lane_width >= 8);
                              });
}

}  // namespace codegen
