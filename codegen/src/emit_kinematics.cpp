// Emits src/kinematics.cpp: frame placements, the end-effector Jacobian and velocity derivatives.
#include <cmath>

#include "emitters.hpp"

namespace codegen {
namespace {

// out = placement of frame f (constant pose in its body frame folded in).
void emit_frame(CodeWriter& w, const KinematicTree& t, int fi, const std::string& out) {
  const TreeFrame& f = t.frames[static_cast<size_t>(fi)];
  w.line("// frame '" + f.name + "'" + (f.body < 0 ? " (fixed to the base)" : " on body " + idx(f.body)));
  const Eigen::Matrix3d R = f.R.unaryExpr([](double x) { return std::fabs(x) < 1e-14 ? 0.0 : x; });
  const auto mat = [&](const Eigen::Matrix3d& M) {
    std::string s;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) s += (s.empty() ? "" : ", ") + lit(M(r, c));
    return s;
  };
  if (f.body < 0) {
    w.line(out + ".rotation << " + mat(R) + ";");
    w.line(out + ".translation = rbd::Vec3(" + lit(f.p.x()) + ", " + lit(f.p.y()) + ", " + lit(f.p.z()) + ");");
    return;
  }
  const std::string Rb = "k.R[" + idx(f.body) + "]", pb = "k.p[" + idx(f.body) + "]";
  if (R.isIdentity(0.0)) {
    w.line(out + ".rotation = " + Rb + ";");
  } else {
    w.open("");
    w.line("rbd::Mat3 Rf;");
    w.line("Rf << " + mat(R) + ";");
    w.line(out + ".rotation.noalias() = " + Rb + " * Rf;");
    w.close();
  }
  std::string sum = pb;
  for (int r = 0; r < 3; ++r) {
    if (f.p[r] == 0.0) continue;
    sum += (f.p[r] < 0 ? " - " + lit(-f.p[r]) : " + " + lit(f.p[r])) + " * " + Rb + ".col(" + idx(r) + ")";
  }
  w.line(out + ".translation = " + sum + ";");
}

}  // namespace

namespace passes {

void ee_frame(CodeWriter& w, const KinematicTree& t, const std::string& out) { emit_frame(w, t, t.ee_frame, out); }

void ee_jacobian_columns(CodeWriter& w, const KinematicTree& t, const std::string& J) {
  const TreeFrame& ee = t.frames[static_cast<size_t>(t.ee_frame)];
  for (int j = 0; j < t.size(); ++j) {
    const std::string c = J + ".col(" + idx(j) + ")";
    if (ee.body >= 0 && t.supports(j, ee.body)) {
      w.line(c + ".head<3>() = k.s[" + idx(j) + "].v + rbd::cross3(k.s[" + idx(j) + "].w, pe);");
      w.line(c + ".tail<3>() = k.s[" + idx(j) + "].w;");
    } else {
      w.line(c + ".setZero();");
    }
  }
}

std::vector<int> ee_chain(const KinematicTree& t) {
  const TreeFrame& ee = t.frames[static_cast<size_t>(t.ee_frame)];
  std::vector<int> chain;
  for (int i = 0; ee.body >= 0 && i < t.size(); ++i)
    if (t.supports(i, ee.body)) chain.push_back(i);
  return chain;
}

void ee_velocity_terms(CodeWriter& w, const KinematicTree& t, const std::string& vel, const std::string& d_dq,
                       const std::string& d_dv) {
  const TreeFrame& ee = t.frames[static_cast<size_t>(t.ee_frame)];
  if (ee.body < 0) {
    w.line(vel + ".setZero();");
    w.line(d_dq + ".setZero();");
    w.line(d_dv + ".setZero();");
    return;
  }
  const std::string B = idx(ee.body);
  w.line("const rbd::Motion& vb = vel[" + B + "];");
  w.line(vel + " = vb.v + rbd::cross3(vb.w, pe);");
  for (int j = 0; j < t.size(); ++j) {
    const std::string J = idx(j);
    if (!t.supports(j, ee.body)) {
      w.line(d_dq + ".col(" + J + ").setZero();");
      w.line(d_dv + ".col(" + J + ").setZero();");
      continue;
    }
    const int p = t.bodies[static_cast<size_t>(j)].parent;
    w.open("");
    w.line("const rbd::Vec3 jl = k.s[" + J + "].v + rbd::cross3(k.s[" + J + "].w, pe);");
    w.line("const rbd::Motion dvb = rbd::cross(k.s[" + J + "], " + (p >= 0 ? "vb - vel[" + idx(p) + "]" : "vb") + ");");
    w.line(d_dq + ".col(" + J + ") = dvb.v + rbd::cross3(dvb.w, pe) + rbd::cross3(vb.w, jl);");
    w.line(d_dv + ".col(" + J + ") = jl;");
    w.close();
  }
}

}  // namespace passes

std::string emit_kinematics(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  const TreeFrame& ee = t.frames[static_cast<size_t>(t.ee_frame)];
  CodeWriter w;
  passes::begin_algorithm_file(w, ctx, "Forward kinematics: placements, end-effector Jacobian and velocity derivatives.");
  w.open("void ee_placement(const VectorQ& q, Placement& oMee) noexcept");
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  emit_frame(w, t, t.ee_frame, "oMee");
  w.close();
  w.line();
  w.open("void link_placements(const VectorQ& q, std::array<Placement, kNumFrames>& oMf) noexcept");
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  for (int f = 0; f < static_cast<int>(t.frames.size()); ++f) emit_frame(w, t, f, "oMf[" + idx(f) + "]");
  w.close();
  w.line();
  w.line("// Column j (joint j supports the frame): angular s_j.w, linear s_j.v + s_j.w x p_ee; other columns 0.");
  w.open("void ee_jacobian(const VectorQ& q, Placement& oMee, Matrix6Q& J) noexcept");
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  w.line("detail::joint_axes(k);");
  emit_frame(w, t, t.ee_frame, "oMee");
  w.line("const rbd::Vec3& pe = oMee.translation;");
  passes::ee_jacobian_columns(w, t, "J");
  w.close();
  w.line();
  w.line("// v_ee = vel_b.v + vel_b.w x p_ee with vel_b the world twist of the frame's body b. For joint j supporting b:");
  w.line("//   d vel_b / dq_j = s_j x (vel_b - vel_parent(j)),  d p_ee / dq_j = J_lin,j,  d v_ee / dv_j = J_lin,j.");
  w.open("void ee_velocity_derivatives(const VectorQ& q, const VectorQ& v, Eigen::Vector3d& ee_linear_velocity,\n"
         "                             Matrix3Q& d_dq, Matrix3Q& d_dv) noexcept");
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  w.line("detail::joint_axes(k);");
  w.line("Placement oMee;");
  emit_frame(w, t, t.ee_frame, "oMee");
  w.line("const rbd::Vec3& pe = oMee.translation;");
  if (ee.body < 0) {
    w.line("(void)v;");
  } else {
    w.line("rbd::Motion vel[kNumBodies];");
    passes::velocities(w, t, passes::ee_chain(t));
  }
  passes::ee_velocity_terms(w, t, "ee_linear_velocity", "d_dq", "d_dv");
  w.close();
  passes::end_algorithm_file(w, ctx);
  return w.str();
}

}  // namespace codegen
