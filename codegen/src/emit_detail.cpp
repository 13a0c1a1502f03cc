// Emits src/model_detail.hpp: the robot's constants and the passes every algorithm shares
// (placements with the constant joint transforms folded in, world joint axes, world inertias,
// the tree-sparse factorisation of M).
#include <cmath>
#include <functional>

#include "emitters.hpp"

namespace codegen {
namespace {

// Rotation entries this small are round-off of the rpy conversion (cos(pi/2) = 6e-17):
// folding them to zero changes results by < 1e-14 and exposes the structure.
double clean(double x) { return std::fabs(x) < 1e-14 ? 0.0 : x; }

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> out(1);
  for (char c : s) {
    if (c == '\n') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

std::string vec3(const Eigen::Vector3d& v) {
  return "rbd::Vec3(" + lit(v.x()) + ", " + lit(v.y()) + ", " + lit(v.z()) + ")";
}

std::string body_comment(const KinematicTree& t, int i) {
  const Body& b = t.bodies[static_cast<size_t>(i)];
  const std::string parent = b.parent < 0 ? "the base '" + t.base_link + "'" : "link '" + t.bodies[static_cast<size_t>(b.parent)].link_name + "'";
  return "// body " + idx(i) + ": link '" + b.link_name + "', joint '" + b.joint_name + "' (" +
         (b.type == JointType::Prismatic ? "prismatic" : "revolute") + " about body z), parent " + parent;
}

void emit_poses(CodeWriter& w, const KinematicTree& t) {
  w.line("// World placement of every body frame: R[i] = R[parent] A_i(q), p[i] = p[parent] + R[parent] t_i(q),");
  w.line("// where A_i = R_T Rz(q) (revolute) or R_T (prismatic) and t_i = p_T (+ q R_T e_z, prismatic).");
  w.open("RBD_INLINE void poses(const VectorQ& q, Kinematics& k) noexcept");
  w.line("double sq[kNv], cq[kNv];");
  w.line("rbd::sincos_array<kNv>(q.data(), sq, cq);");
  for (int i = 0; i < t.size(); ++i) {
    const Body& b = t.bodies[static_cast<size_t>(i)];
    Eigen::Matrix3d RT = b.R.unaryExpr([](double x) { return clean(x); });
    const std::string qi = "q[" + idx(i) + "]";
    const std::string Ri = "k.R[" + idx(i) + "]", pi = "k.p[" + idx(i) + "]";
    w.line(body_comment(t, i));
    w.open("");
    std::string A[3][3];
    if (b.type == JointType::Revolute) {
      w.line("const double s = sq[" + idx(i) + "], c = cq[" + idx(i) + "];");
      for (int r = 0; r < 3; ++r) {
        A[r][0] = linear_combination({{RT(r, 0), "c"}, {RT(r, 1), "s"}});
        A[r][1] = linear_combination({{RT(r, 1), "c"}, {-RT(r, 0), "s"}});
        A[r][2] = lit(RT(r, 2));
      }
    } else {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) A[r][c] = lit(RT(r, c));
    }
    // Translation of the body origin in the parent frame: p_T, plus q R_T e_z for a prismatic joint.
    std::string tr[3];
    for (int r = 0; r < 3; ++r) {
      tr[r] = lit(b.p[r]);
      if (b.type == JointType::Prismatic && RT(r, 2) != 0.0) {
        const std::string moving = linear_combination({{RT(r, 2), qi}});
        tr[r] = b.p[r] == 0.0 ? moving : tr[r] + " + " + moving;
      }
    }
    // entry by entry (no comma initialiser: in these long inlined passes GCC stops inlining it)
    std::string Aexpr;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) Aexpr += (Aexpr.empty() || c > 0 ? "" : "\n") + std::string(c ? " " : "") + "A(" + idx(r) + ", " + idx(c) + ") = " + A[r][c] + ";";
    }
    if (b.parent < 0) {
      w.line("rbd::Mat3& A = " + Ri + ";");
      for (const auto& l : split_lines(Aexpr)) w.line(l);
      w.line(pi + " = rbd::Vec3(" + tr[0] + ", " + tr[1] + ", " + tr[2] + ");");
    } else {
      const std::string Rp = "k.R[" + idx(b.parent) + "]", pp = "k.p[" + idx(b.parent) + "]";
      w.line("rbd::Mat3 A;");
      for (const auto& l : split_lines(Aexpr)) w.line(l);
      w.line(Ri + ".noalias() = " + Rp + " * A;");
      std::string sum = pp;
      for (int r = 0; r < 3; ++r) {
        if (tr[r] == "0.0") continue;
        const bool constant = b.type == JointType::Revolute;
        sum += constant ? (b.p[r] < 0 ? " - " + lit(-b.p[r]) : " + " + lit(b.p[r])) + " * " + Rp + ".col(" + idx(r) + ")"
                        : " + (" + tr[r] + ") * " + Rp + ".col(" + idx(r) + ")";
      }
      w.line(pi + " = " + sum + ";");
    }
    w.close();
  }
  w.close();
  w.line();
}

// An inline routine of model_detail.hpp: the comment line, `signature`, body(i) for every body i.
void per_body_routine(CodeWriter& w, const KinematicTree& t, const std::string& comment, const std::string& signature,
                      const std::function<void(int)>& body) {
  w.line(comment);
  w.open(signature);
  for (int i = 0; i < t.size(); ++i) body(i);
  w.close();
  w.line();
}

void emit_axes(CodeWriter& w, const KinematicTree& t) {
  per_body_routine(w, t, "// Joint motion subspaces in world coordinates (the body z axis, as a Pluecker line).",
                   "RBD_INLINE void joint_axes(Kinematics& k) noexcept", [&](int i) {
                     const std::string I = idx(i);
                     if (t.bodies[static_cast<size_t>(i)].type == JointType::Revolute) {
                       w.line("k.s[" + I + "].w = k.R[" + I + "].col(2);");
                       w.line("k.s[" + I + "].v = rbd::cross3(k.p[" + I + "], k.s[" + I + "].w);");
                     } else {
                       w.line("k.s[" + I + "].w.setZero();");
                       w.line("k.s[" + I + "].v = k.R[" + I + "].col(2);");
                     }
                   });
}

void emit_inertia(CodeWriter& w, const Body& b, int i) {
  if (b.mass > 0.0) {
    const Eigen::Vector3d c = b.h / b.mass;
    w.line("// body " + idx(i) + " '" + b.link_name + "': mass " + lit(b.mass) + " kg, centre of mass " + lit(c.x()) + ", " +
           lit(c.y()) + ", " + lit(c.z()) + " (body frame)");
  } else {
    w.line("// body " + idx(i) + " '" + b.link_name + "': massless (rotational inertia only, or none)");
  }
  w.open("");
  w.line("rbd::Mat3 I;");
  const Eigen::Matrix3d& I = b.I;
  for (int r = 0; r < 3; ++r) {
    std::string row;
    for (int c = 0; c < 3; ++c) row += std::string(c ? " " : "") + "I(" + idx(r) + ", " + idx(c) + ") = " + lit(I(r, c)) + ";";
    w.line(row);
  }
  w.line("Y[" + idx(i) + "] = rbd::to_world(" + lit(b.mass) + ", " + vec3(b.h) + ", I, k.R[" + idx(i) + "], k.p[" + idx(i) +
         "]);");
  w.close();
}

void emit_inertias(CodeWriter& w, const KinematicTree& t) {
  per_body_routine(w, t, "// Body inertias (merged fixed links included) in world coordinates.",
                   "RBD_INLINE void world_inertias(const Kinematics& k, rbd::Inertia* Y) noexcept",
                   [&](int i) { emit_inertia(w, t.bodies[static_cast<size_t>(i)], i); });
}

// Featherstone's LTDL (RBDA 6.5) unrolled for this tree, in place: from M, H holds L (strictly below the
// diagonal, ancestors only) and Dinv the inverse of D, with M = L^T D L.
void emit_ltdl(CodeWriter& w, const KinematicTree& t) {
  w.line("MatrixQ H = M;");
  w.line("double Dinv[kNv];");
  for (int k = t.size() - 1; k >= 0; --k) {
    const std::string K = idx(k);
    w.line("Dinv[" + K + "] = 1.0 / H(" + K + ", " + K + ");");
    for (int i = t.parent(k); i >= 0; i = t.parent(i)) {
      const std::string I = idx(i);
      w.open("");
      w.line("const double a = H(" + K + ", " + I + ") * Dinv[" + K + "];");
      for (int j = i; j >= 0; j = t.parent(j)) w.line("H(" + I + ", " + idx(j) + ") -= a * H(" + K + ", " + idx(j) + ");");
      w.line("H(" + K + ", " + I + ") = a;");
      w.close();
    }
  }
}

// The LTDL (emit_ltdl), then M^-1 = L^-1 D^-1 L^-T.
void emit_inverse(CodeWriter& w, const KinematicTree& t) {
  const int n = t.size();
  w.line("// M^-1 from M: M = L^T D L with L unit lower-triangular and the tree's sparsity (RBDA 6.5),");
  w.line("// N = L^-1 (same sparsity), M^-1 = N D^-1 N^T. Only ancestor pairs are touched.");
  w.open("RBD_INLINE void invert_inertia(const MatrixQ& M, MatrixQ& Minv) noexcept");
  emit_ltdl(w, t);
  // N = L^-1: N_ii = 1, N_ij = -L_ij - sum_{j < k < i on the path} N_ik L_kj.
  w.line("MatrixQ N;  // lower triangle, ancestors only");
  for (int i = 0; i < n; ++i) {
    for (int j = t.parent(i); j >= 0; j = t.parent(j)) {
      std::string e = "-H(" + idx(i) + ", " + idx(j) + ")";
      for (int k = t.parent(i); k != j; k = t.parent(k)) e += " - N(" + idx(i) + ", " + idx(k) + ") * H(" + idx(k) + ", " + idx(j) + ")";
      w.line("N(" + idx(i) + ", " + idx(j) + ") = " + e + ";");
    }
  }
  // Minv_ij = sum over common ancestors k of N_ik Dinv_k N_jk.
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      std::string e;
      for (int k = j; k >= 0; k = t.parent(k)) {
        if (!t.supports(k, i)) continue;
        const std::string nik = (k == i) ? "" : "N(" + idx(i) + ", " + idx(k) + ") * ";
        const std::string njk = (k == j) ? "" : " * N(" + idx(j) + ", " + idx(k) + ")";
        e += (e.empty() ? "" : " + ") + nik + "Dinv[" + idx(k) + "]" + njk;
      }
      if (e.empty()) e = "0.0";
      w.line("Minv(" + idx(i) + ", " + idx(j) + ") = " + e + ";");
      if (i != j) w.line("Minv(" + idx(j) + ", " + idx(i) + ") = Minv(" + idx(i) + ", " + idx(j) + ");");
    }
  }
  w.close();
  w.line();
}

// M x = b with the same factorisation: M = L^T D L, so y = L^-T b (leaves to root), z = D^-1 y,
// x = L^-1 z (root to leaves); only ancestor pairs are touched.
void emit_solve(CodeWriter& w, const KinematicTree& t) {
  const int n = t.size();
  w.line("// x = M^-1 b by the same tree-sparse factorisation M = L^T D L (RBDA 6.5): x = L^-1 D^-1 L^-T b.");
  w.open("RBD_INLINE void solve_inertia(const MatrixQ& M, const VectorQ& b, VectorQ& x) noexcept");
  emit_ltdl(w, t);
  w.line("VectorQ y = b;");
  for (int i = n - 1; i >= 0; --i)
    for (int j = t.parent(i); j >= 0; j = t.parent(j)) w.line("y[" + idx(j) + "] -= H(" + idx(i) + ", " + idx(j) + ") * y[" + idx(i) + "];");
  for (int i = 0; i < n; ++i) {
    std::string e = "y[" + idx(i) + "] * Dinv[" + idx(i) + "]";
    for (int j = t.parent(i); j >= 0; j = t.parent(j)) e += " - H(" + idx(i) + ", " + idx(j) + ") * x[" + idx(j) + "]";
    w.line("x[" + idx(i) + "] = " + e + ";");
  }
  w.close();
  w.line();
}

}  // namespace

std::string emit_detail(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  CodeWriter w;
  w.line(banner(ctx, "Internal passes shared by the algorithm files of robot '" + t.robot_name + "'."));
  w.line("#pragma once");
  w.line();
  w.line("#include <cmath>");
  w.line();
  w.line("#include \"" + robot_dir(ctx) + "/dynamics.hpp\"");
  w.line("#include \"rbd/sincos.hpp\"");
  w.line("#include \"rbd/spatial.hpp\"");
  w.line();
  w.open("namespace " + ctx.ns + "::detail");
  w.line();
  w.line("// Gravity enters as an acceleration of the base (RBDA 5.3): a_0 = -g.");
  w.open("RBD_INLINE rbd::Motion base_acceleration() noexcept");
  w.line("return {rbd::Vec3::Zero(), " + vec3(-t.gravity) + "};");
  w.close();
  w.line();
  w.line("// World placement (R, p) of every body frame and the joint axes s in world coordinates.");
  w.open("struct Kinematics");
  w.line("rbd::Mat3 R[kNumBodies];");
  w.line("rbd::Vec3 p[kNumBodies];");
  w.line("rbd::Motion s[kNumBodies];");
  w.close("};");
  w.line();
  emit_poses(w, t);
  emit_axes(w, t);
  emit_inertias(w, t);
  emit_inverse(w, t);
  emit_solve(w, t);
  w.close("}  // namespace " + ctx.ns + "::detail");
  return w.str();
}

}  // namespace codegen
