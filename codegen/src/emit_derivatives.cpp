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

std::string parent_of(const KinematicTree& t, int i) { return idx(t.bodies[static_cast<size_t>(i)].parent); }

// Forward pass: vel, sd, acc (with the given joint accelerations, or none), momentum h, f, V, Yc.
// acc_expr: name of the joint-acceleration vector, or "" for zero.
void forward(CodeWriter& w, const KinematicTree& t, const std::string& joint_acc) {
  w.line("const rbd::Motion a0 = detail::base_acceleration();");
  w.line("rbd::Motion vel[kNumBodies], sd[kNumBodies], acc[kNumBodies];");
  w.line("rbd::Force h[kNumBodies], F[kNumBodies];");
  w.line("rbd::Inertia Yc[kNumBodies], Vc[kNumBodies];");
  for (int i = 0; i < t.size(); ++i) {
    const std::string I = idx(i);
    const bool root = t.bodies[static_cast<size_t>(i)].parent < 0;
    const std::string P = parent_of(t, i);
    w.line("// body " + I + " '" + t.bodies[static_cast<size_t>(i)].link_name + "'");
    w.line("vel[" + I + "] = " + (root ? std::string() : "vel[" + P + "] + ") + "k.s[" + I + "] * v[" + I + "];");
    w.line("sd[" + I + "] = rbd::cross(vel[" + I + "], k.s[" + I + "]);");
    w.line("acc[" + I + "] = " + (root ? std::string("a0") : "acc[" + P + "]") +
           (joint_acc.empty() ? std::string() : " + k.s[" + I + "] * " + joint_acc + "[" + I + "]") + " + sd[" + I + "] * v[" + I + "];");
    w.line("h[" + I + "] = Y[" + I + "] * vel[" + I + "];");
    w.line("F[" + I + "] = Y[" + I + "] * acc[" + I + "] + rbd::cross(vel[" + I + "], h[" + I + "]);");
    w.line("Vc[" + I + "] = rbd::variation(Y[" + I + "], vel[" + I + "]);");
    w.line("Yc[" + I + "] = Y[" + I + "];");
  }
  passes::composite_sums(w, t, {"Yc", "Vc", "h"});
}

void alphas(CodeWriter& w, const KinematicTree& t) {
  w.line("rbd::Motion alpha[kNumBodies];");
  for (int i = 0; i < t.size(); ++i) {
    const std::string I = idx(i);
    if (t.bodies[static_cast<size_t>(i)].parent < 0) {
      w.line("alpha[" + I + "] = -rbd::cross(k.s[" + I + "], a0);");
    } else {
      const std::string P = parent_of(t, i);
      w.line("alpha[" + I + "] = -(rbd::cross(k.s[" + I + "], acc[" + P + "]) + rbd::cross(sd[" + I + "], vel[" + P + "]));");
    }
  }
}

// The entries of dtau/dq and dtau/dv from the composite quantities (see the header comment).
void entries(CodeWriter& w, const KinematicTree& t, const std::string& dq, const std::string& dv, bool zero_velocity) {
  const int n = t.size();
  for (int i = 0; i < n; ++i) {
    const std::string I = idx(i);
    w.line("// row " + I + " and column " + I + " above the diagonal");
    w.open("");
    w.line("const rbd::Force m = Yc[" + I + "] * k.s[" + I + "];");
    if (!zero_velocity) w.line("const rbd::Force pv = Vc[" + I + "] * k.s[" + I + "] - rbd::cross(k.s[" + I + "], h[" + I + "]);");
    for (int j = i; j >= 0; j = t.bodies[static_cast<size_t>(j)].parent) {
      const std::string J = idx(j);
      if (zero_velocity) {
        w.line(dq + "(" + I + ", " + J + ") = rbd::dot(alpha[" + J + "], m);");
      } else {
        w.line(dq + "(" + I + ", " + J + ") = rbd::dot(sd[" + J + "], pv) + rbd::dot(alpha[" + J + "], m);");
        w.line(dv + "(" + I + ", " + J + ") = rbd::dot(k.s[" + J + "], pv) + 2.0 * rbd::dot(sd[" + J + "], m);");
      }
    }
    bool has_ancestor = t.bodies[static_cast<size_t>(i)].parent >= 0;
    if (has_ancestor) {
      if (zero_velocity) {
        w.line("const rbd::Force wq = rbd::cross(k.s[" + I + "], F[" + I + "]) + Yc[" + I + "] * alpha[" + I + "];");
      } else {
        w.line("const rbd::Force wq = rbd::cross(k.s[" + I + "], F[" + I + "]) + rbd::cross(sd[" + I + "], h[" + I + "]) + Vc[" + I +
               "] * sd[" + I + "] + Yc[" + I + "] * alpha[" + I + "];");
        w.line("const rbd::Force wv = rbd::cross(k.s[" + I + "], h[" + I + "]) + Vc[" + I + "] * k.s[" + I + "] + Yc[" + I +
               "] * sd[" + I + "] * 2.0;");
      }
      for (int a = t.bodies[static_cast<size_t>(i)].parent; a >= 0; a = t.bodies[static_cast<size_t>(a)].parent) {
        const std::string A = idx(a);
        w.line(dq + "(" + A + ", " + I + ") = rbd::dot(k.s[" + A + "], wq);");
        if (!zero_velocity) w.line(dv + "(" + A + ", " + I + ") = rbd::dot(k.s[" + A + "], wv);");
      }
    }
    w.close();
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (!t.supports(i, j) && !t.supports(j, i)) {
        w.line(dq + "(" + idx(i) + ", " + idx(j) + ") = 0.0;");
        if (!zero_velocity) w.line(dv + "(" + idx(i) + ", " + idx(j) + ") = 0.0;");
      }
}

void prologue(CodeWriter& w) {
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  w.line("detail::joint_axes(k);");
  passes::world_inertias(w);
}

}  // namespace

std::string emit_rnea_derivatives(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Analytic derivatives of inverse dynamics (world coordinates).");
  w.open("void rnea_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& a, MatrixQ& dtau_dq,\n"
         "                      MatrixQ& dtau_dv) noexcept");
  prologue(w);
  forward(w, t, "a");
  passes::composite_sums(w, t, {"F"});
  alphas(w, t);
  entries(w, t, "dtau_dq", "dtau_dv", false);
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
  const KinematicTree& t = ctx.tree;
  const int n = t.size();
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Forward dynamics with its analytic derivatives in one call (what an FDDP node needs).");
  w.open("void aba_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq, MatrixQ& dddq_dq,\n"
         "                     MatrixQ& dddq_dv, MatrixQ& Minv) noexcept");
  prologue(w);
  forward(w, t, "");
  w.line("// bias forces at zero joint acceleration, summed over subtrees");
  w.line("rbd::Force Fb[kNumBodies];");
  for (int i = 0; i < n; ++i) w.line("Fb[" + idx(i) + "] = F[" + idx(i) + "];");
  passes::composite_sums(w, t, {"Fb"});
  w.line("// M from the composite inertias, nle from the bias forces, then ddq");
  w.line("MatrixQ M;");
  w.line("VectorQ rhs;");
  for (int j = 0; j < n; ++j) {
    const std::string J = idx(j);
    const double arm = t.bodies[static_cast<size_t>(j)].armature;
    w.open("");
    w.line("const rbd::Force m = Yc[" + J + "] * k.s[" + J + "];");
    w.line("M(" + J + ", " + J + ") = rbd::dot(k.s[" + J + "], m)" + (arm != 0.0 ? " + " + lit(arm) : "") + ";");
    for (int i = t.bodies[static_cast<size_t>(j)].parent; i >= 0; i = t.bodies[static_cast<size_t>(i)].parent)
      w.line("M(" + idx(i) + ", " + J + ") = M(" + J + ", " + idx(i) + ") = rbd::dot(k.s[" + idx(i) + "], m);");
    w.line("rhs[" + J + "] = tau[" + J + "] - rbd::dot(k.s[" + J + "], Fb[" + J + "]);");
    w.close();
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (!t.supports(i, j)) w.line("M(" + idx(i) + ", " + idx(j) + ") = M(" + idx(j) + ", " + idx(i) + ") = 0.0;");
  w.line("detail::invert_inertia(M, Minv);");
  w.line("ddq.noalias() = Minv * rhs;");
  w.line("// add the joint accelerations: acc_i += da_i, f_i += Y_i da_i");
  w.line("rbd::Motion da[kNumBodies];");
  for (int i = 0; i < n; ++i) {
    const std::string I = idx(i);
    const bool root = t.bodies[static_cast<size_t>(i)].parent < 0;
    w.line("da[" + I + "] = " + (root ? std::string() : "da[" + parent_of(t, i) + "] + ") + "k.s[" + I + "] * ddq[" + I + "];");
    w.line("acc[" + I + "] = acc[" + I + "] + da[" + I + "];");
    w.line("F[" + I + "] += Y[" + I + "] * da[" + I + "];");
  }
  passes::composite_sums(w, t, {"F"});
  alphas(w, t);
  w.line("MatrixQ dtau_dq, dtau_dv;");
  entries(w, t, "dtau_dq", "dtau_dv", false);
  w.line("dddq_dq.noalias() = -Minv * dtau_dq;");
  w.line("dddq_dv.noalias() = -Minv * dtau_dv;");
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

}  // namespace codegen
