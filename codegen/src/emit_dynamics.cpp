// Emits rnea.cpp, crba.cpp, minv.cpp and aba.cpp: the world-frame recursive algorithms
// (RBDA ch. 5-7 in world coordinates: tree sums need no coordinate transforms).
#include "emitters.hpp"

namespace codegen {
namespace {

std::string parent_or(const KinematicTree& t, int i, const std::string& arr, const std::string& base) {
  const int p = t.bodies[static_cast<size_t>(i)].parent;
  return p >= 0 ? arr + "[" + idx(p) + "]" : base;
}

void prologue(CodeWriter& w, bool axes, bool inertias) {
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  if (axes) w.line("detail::joint_axes(k);");
  if (inertias) passes::world_inertias(w);
}

// RNEA in world coordinates:
//   vel_i = vel_p + s_i v_i,  acc_i = acc_p + s_i a_i + (vel_i x s_i) v_i  (acc_base = -g),
//   f_i = Y_i acc_i + vel_i x* Y_i vel_i,  F_i = sum over the subtree,  tau_i = s_i . F_i (+ armature a_i).
void emit_rnea_body(CodeWriter& w, const KinematicTree& t, bool with_v, bool with_a) {
  const int n = t.size();
  prologue(w, true, true);
  w.line("const rbd::Motion a0 = detail::base_acceleration();");
  if (!with_v && !with_a) {
    w.line("rbd::Force f[kNumBodies];");
    for (int i = 0; i < n; ++i) w.line("f[" + idx(i) + "] = Y[" + idx(i) + "] * a0;");
  } else {
    w.line("rbd::Motion vel[kNumBodies], acc[kNumBodies];");
    w.line("rbd::Force f[kNumBodies];");
    if (with_v) passes::velocities(w, t);
    for (int i = 0; i < n; ++i) {
      const std::string I = idx(i);
      std::string acc = parent_or(t, i, "acc", "a0");
      if (with_a) acc += " + k.s[" + I + "] * a[" + I + "]";
      if (with_v) acc += " + rbd::cross(vel[" + I + "], k.s[" + I + "]) * v[" + I + "]";
      w.line("acc[" + I + "] = " + acc + ";");
      if (with_v) {
        w.line("f[" + I + "] = Y[" + I + "] * acc[" + I + "] + rbd::cross(vel[" + I + "], Y[" + I + "] * vel[" + I + "]);");
      } else {
        w.line("f[" + I + "] = Y[" + I + "] * acc[" + I + "];");
      }
    }
  }
  passes::composite_sums(w, t, {"f"});
}

}  // namespace

std::string emit_rnea(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Recursive Newton-Euler inverse dynamics (world coordinates).");
  w.open("void rnea(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorQ& tau) noexcept");
  emit_rnea_body(w, t, true, true);
  for (int i = 0; i < t.size(); ++i) {
    const std::string I = idx(i);
    const double arm = t.bodies[static_cast<size_t>(i)].armature;
    w.line("tau[" + I + "] = rbd::dot(k.s[" + I + "], f[" + I + "])" + (arm != 0.0 ? " + " + lit(arm) + " * a[" + I + "]" : "") + ";");
  }
  w.close();
  w.line();
  w.open("void nle(const VectorQ& q, const VectorQ& v, VectorQ& out) noexcept");
  emit_rnea_body(w, t, true, false);
  for (int i = 0; i < t.size(); ++i) w.line("out[" + idx(i) + "] = rbd::dot(k.s[" + idx(i) + "], f[" + idx(i) + "]);");
  w.close();
  w.line();
  w.open("void rnea_local(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorQ& tau) noexcept");
  passes::local_frame_rnea(w, t, true, "tau");
  w.close();
  w.line();
  w.open("void nle_local(const VectorQ& q, const VectorQ& v, VectorQ& out) noexcept");
  passes::local_frame_rnea(w, t, false, "out");
  w.close();
  w.line();
  w.line("// Gravity alone needs only masses and first moments (passes::gravity_moments), not RNEA's inertias.");
  w.open("void gravity(const VectorQ& q, VectorQ& g) noexcept");
  passes::gravity_moments(w, t, false);
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

// CRBA in world coordinates: Yc_i = sum of Y over the subtree; M_ij = s_i . (Yc_j s_j) for i
// supporting j (M_ji by symmetry); zero for unrelated branches; armature on the diagonal.
static void emit_crba_body(CodeWriter& w, const KinematicTree& t, const std::string& M) {
  const int n = t.size();
  passes::composite_sums(w, t, {"Y"});
  for (int j = 0; j < n; ++j) {
    const std::string J = idx(j);
    w.open("");
    w.line("const rbd::Force m = Y[" + J + "] * k.s[" + J + "];");
    for (int i = j; i >= 0; i = t.bodies[static_cast<size_t>(i)].parent) {
      const std::string I = idx(i);
      const double arm = t.bodies[static_cast<size_t>(j)].armature;
      if (i == j) {
        w.line(M + "(" + J + ", " + J + ") = rbd::dot(k.s[" + J + "], m)" + (arm != 0.0 ? " + " + lit(arm) : "") + ";");
      } else {
        w.line(M + "(" + I + ", " + J + ") = " + M + "(" + J + ", " + I + ") = rbd::dot(k.s[" + I + "], m);");
      }
    }
    w.close();
  }
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (!t.supports(i, j) && !t.supports(j, i)) w.line(M + "(" + idx(i) + ", " + idx(j) + ") = " + M + "(" + idx(j) + ", " + idx(i) + ") = 0.0;");
}

std::string emit_crba(const EmitContext& ctx) {
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Composite-rigid-body algorithm: joint-space inertia matrix (world coordinates).", "lane_passes.hpp");
  w.open("void crba(const VectorQ& q, MatrixQ& M) noexcept");
  prologue(w, true, true);
  emit_crba_body(w, ctx.tree, "M");
  w.close();
  w.line();
  w.open("void crba_lanes(const VectorQ& q, MatrixQ& M) noexcept");
  w.line("detail::LanePass d;");
  w.line("detail::composite_inertias(q, d);");
  w.line("detail::mass_matrix(d, M);");
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

std::string emit_minv(const EmitContext& ctx) {
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Inverse of the joint-space inertia matrix (CRBA + tree-sparse LTDL).");
  w.open("void minv(const VectorQ& q, MatrixQ& Minv) noexcept");
  prologue(w, true, true);
  w.line("MatrixQ M;");
  emit_crba_body(w, ctx.tree, "M");
  w.line("detail::invert_inertia(M, Minv);");
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

// Articulated-body algorithm (RBDA 7.3) in world coordinates: the articulated inertias IA and
// bias forces pA of the children are added to the parent without transforms.
std::string emit_aba(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  const int n = t.size();
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Articulated-body algorithm: forward dynamics (world coordinates).");
  w.open("void aba_crba(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq) noexcept");
  w.line("VectorQ nle;");
  w.open("");
  passes::local_frame_rnea(w, t, false, "nle");
  w.close();
  w.line("MatrixQ M;");
  w.open("");
  prologue(w, true, true);
  emit_crba_body(w, t, "M");
  w.close();
  w.line("detail::solve_inertia(M, tau - nle, ddq);");
  w.close();
  w.line();
  w.open("void aba(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq) noexcept");
  prologue(w, true, true);
  w.line("// pass 1: velocities, velocity-product accelerations c, rigid-body inertias and bias forces");
  w.line("rbd::Motion vel[kNumBodies];");
  w.line("rbd::Vec6 S[kNumBodies], c[kNumBodies], pA[kNumBodies], U[kNumBodies];");
  w.line("rbd::SymMat6 IA[kNumBodies];");
  w.line("double D[kNumBodies], u[kNumBodies];");
  passes::velocities(w, t);
  for (int i = 0; i < n; ++i) {
    const std::string I = idx(i);
    w.line("S[" + I + "] = rbd::to_vector(k.s[" + I + "]);");
    w.line("c[" + I + "] = rbd::to_vector(rbd::cross(vel[" + I + "], k.s[" + I + "]) * v[" + I + "]);");
    w.line("IA[" + I + "] = rbd::to_sym(Y[" + I + "]);");
    w.line("pA[" + I + "] = rbd::to_vector(rbd::cross(vel[" + I + "], Y[" + I + "] * vel[" + I + "]));");
  }
  w.line("// pass 2: articulated inertias, leaves first");
  for (int i = n - 1; i >= 0; --i) {
    const std::string I = idx(i);
    const Body& b = t.bodies[static_cast<size_t>(i)];
    w.line("U[" + I + "] = IA[" + I + "] * S[" + I + "];");
    w.line("D[" + I + "] = S[" + I + "].dot(U[" + I + "])" + (b.armature != 0.0 ? " + " + lit(b.armature) : "") + ";");
    w.line("u[" + I + "] = tau[" + I + "] - S[" + I + "].dot(pA[" + I + "]);");
    if (b.parent >= 0) {
      // Ia = IA - U U^T / D;  pa = pA + Ia c + U u / D = pA + IA c + U (u - U.c) / D
      const std::string P = idx(b.parent);
      w.open("");
      w.line("const double Dinv = 1.0 / D[" + I + "];");
      w.line("pA[" + P + "] += pA[" + I + "] + IA[" + I + "] * c[" + I + "] + U[" + I + "] * ((u[" + I + "] - U[" + I + "].dot(c[" + I + "])) * Dinv);");
      w.line("rbd::add_downdated(IA[" + P + "], IA[" + I + "], U[" + I + "], Dinv);");
      w.close();
    }
  }
  w.line("// pass 3: accelerations, root first");
  w.line("const rbd::Vec6 a0 = rbd::to_vector(detail::base_acceleration());");
  w.line("rbd::Vec6 acc[kNumBodies];");
  for (int i = 0; i < n; ++i) {
    const std::string I = idx(i);
    const int p = t.bodies[static_cast<size_t>(i)].parent;
    w.line("acc[" + I + "] = " + (p >= 0 ? "acc[" + idx(p) + "]" : std::string("a0")) + " + c[" + I + "];");
    w.line("ddq[" + I + "] = (u[" + I + "] - U[" + I + "].dot(acc[" + I + "])) / D[" + I + "];");
    w.line("acc[" + I + "] += S[" + I + "] * ddq[" + I + "];");
  }
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

}  // namespace codegen
