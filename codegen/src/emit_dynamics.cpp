// Emits rnea.cpp, crba.cpp, minv.cpp and aba.cpp, each in the formulation that is fastest for a serial
// arm (the comparison with the other formulations: bench/README.md):
// - RNEA and nle in body (local) coordinates, where every joint axis is e_z and the constant joint
//   transforms are sparse (emit_local_frame.cpp), rather than the world-frame RNEA;
// - CRBA (and M^-1) from the composite inertias in body lanes (emit_lane_passes.cpp), rather than the
//   scalar world-frame CRBA;
// - forward dynamics as nle (local frame) + CRBA (lanes) + the tree-sparse L^T D L solve, rather than
//   the world-frame articulated-body algorithm.
#include "emitters.hpp"

namespace codegen {

std::string emit_rnea(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Recursive Newton-Euler inverse dynamics (body coordinates).");
  w.open("void rnea(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorQ& tau) noexcept");
  passes::local_frame_rnea(w, t, true, "tau");
  w.close();
  w.line();
  w.open("void nle(const VectorQ& q, const VectorQ& v, VectorQ& out) noexcept");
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

// CRBA: Yc_i = sum of the world inertias over the subtree; M_ij = s_i . (Yc_j s_j) for i supporting j
// (M_ji by symmetry); zero for unrelated branches; armature on the diagonal (lane_passes.hpp).
std::string emit_crba(const EmitContext& ctx) {
  return passes::routine_file(ctx, "Composite-rigid-body algorithm: joint-space inertia matrix (body lanes).",
                              "lane_passes.hpp", "void crba(const VectorQ& q, MatrixQ& M) noexcept", [](CodeWriter& w) {
                                passes::composite_inertias(w);
                                w.line("detail::mass_matrix(d, M);");
                              });
}

std::string emit_minv(const EmitContext& ctx) {
  return passes::routine_file(ctx, "Inverse of the joint-space inertia matrix (CRBA + tree-sparse LTDL).",
                              "lane_passes.hpp", "void minv(const VectorQ& q, MatrixQ& Minv) noexcept", [](CodeWriter& w) {
                                passes::composite_inertias(w);
                                w.line("MatrixQ M;");
                                w.line("detail::mass_matrix(d, M);");
                                w.line("detail::invert_inertia(M, Minv);");
                              });
}

// Forward dynamics ddq = M^-1 (tau - nle): nle by the body-coordinate RNEA at zero acceleration, M by the
// lane CRBA, then the tree-sparse factorisation M = L^T D L (RBDA 6.5) solves for ddq.
std::string emit_aba(const EmitContext& ctx) {
  const auto body = [&](CodeWriter& w) {
    w.line("VectorQ nle;");
    w.open("");
    passes::local_frame_rnea(w, ctx.tree, false, "nle");
    w.close();
    w.line("MatrixQ M;");
    w.open("");
    passes::composite_inertias(w);
    w.line("detail::mass_matrix(d, M);");
    w.close();
    w.line("detail::solve_inertia(M, tau - nle, ddq);");
  };
  return passes::routine_file(ctx, "Forward dynamics: nle (body coordinates) + CRBA (body lanes) + tree-sparse solve.",
                              "lane_passes.hpp",
                              "void aba(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq) noexcept", body);
}

}  // namespace codegen
