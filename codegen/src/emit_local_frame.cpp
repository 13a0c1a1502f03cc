// The local-frame (body-coordinate) formulation of RNEA, RobCoGen-style: every quantity of body i in
// its own frame, where the joint axis is e_z; the parent-to-body transform is the constant joint-origin
// transform (R_T, p_T; with the iiwa's URDF a signed permutation and a translation along one axis) followed
// by a rotation about z by q (or a translation along z for a prismatic joint). The generator unrolls
// every product with the constant transforms and inertias and drops the zero terms; the compiler does
// the common-subexpression elimination over the unrolled expressions.
//
// Featherstone's RNEA (RBDA 5.3) in body coordinates, X_i = parent-to-body motion transform:
//   vel_i = X_i vel_p + s_i v_i,   acc_i = X_i acc_p + s_i a_i + (vel_i x s_i) v_i   (acc_base = -g),
//   f_i = I_i acc_i + vel_i x* I_i vel_i,   F_p += X_i^T F_i (leaves first),   tau_i = s_i . F_i,
// with s_i = (e_z, 0) (revolute) or (0, e_z) (prismatic), so s_i . F_i is one component.
// Motion transform: (w, v) -> (E w, E (v - r x w)); force transform back: (n, f) -> (E^T n + r x E^T f, E^T f),
// E = Rz(q)^T R_T^T, r = p_T (+ q R_T e_z, prismatic).
#include <array>
#include <cmath>

#include "emitters.hpp"

namespace codegen {
namespace {

using V3 = std::array<std::string, 3>;  // three C++ expressions; "0.0" is an exact zero

bool zero(const std::string& e) { return e == "0.0"; }
bool simple(const std::string& e) { return e.find_first_of(" +-*/(") == std::string::npos; }
double clean(double x) { return std::fabs(x) < 1e-14 ? 0.0 : x; }

// Binds every non-trivial entry to `const double <name><c>` and returns the names.
V3 named(CodeWriter& w, const std::string& name, const V3& e) {
  V3 out;
  for (int c = 0; c < 3; ++c) {
    if (zero(e[c]) || simple(e[c])) {
      out[c] = e[c];
    } else {
      w.line("const double " + name + idx(c) + " = " + e[c] + ";");
      out[c] = name + idx(c);
    }
  }
  return out;
}

// a + s b for expressions (s = +-1), folding zeros.
std::string sum(const std::string& a, const std::string& b, double s = 1.0) {
  if (zero(b)) return a;
  const std::string bb = simple(b) ? b : "(" + b + ")";
  if (zero(a)) return s > 0 ? b : "-" + bb;
  return a + (s > 0 ? " + " : " - ") + bb;
}
V3 sum(const V3& a, const V3& b, double s = 1.0) { return {sum(a[0], b[0], s), sum(a[1], b[1], s), sum(a[2], b[2], s)}; }

// M x with a constant matrix (x: names or "0.0").
V3 times(const Eigen::Matrix3d& M, const V3& x) {
  V3 r;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::pair<double, std::string>> terms;
    for (int j = 0; j < 3; ++j)
      if (!zero(x[j])) terms.push_back({clean(M(i, j)), x[j]});
    r[i] = linear_combination(terms);
  }
  return r;
}

// r x x with a constant r.
V3 cross(const Eigen::Vector3d& r, const V3& x) {
  const auto lc = [&](double a, const std::string& p, double b, const std::string& m) {
    std::vector<std::pair<double, std::string>> terms;
    if (!zero(p)) terms.push_back({a, p});
    if (!zero(m)) terms.push_back({-b, m});
    return linear_combination(terms);
  };
  return {lc(r[1], x[2], r[2], x[1]), lc(r[2], x[0], r[0], x[2]), lc(r[0], x[1], r[1], x[0])};
}

// x scaled by the named scalar s.
V3 scaled(const V3& x, const std::string& s) {
  V3 r;
  for (int c = 0; c < 3; ++c) r[c] = zero(x[c]) ? "0.0" : s + " * " + (simple(x[c]) ? x[c] : "(" + x[c] + ")");
  return r;
}

// Rz(q)^T x (into the rotated frame) and Rz(q) x (back), with c = cos q, s = sin q; x: names.
V3 rz_transposed(const V3& x) {
  return {sum(zero(x[0]) ? "0.0" : "c * " + x[0], zero(x[1]) ? "0.0" : "s * " + x[1]),
          sum(zero(x[1]) ? "0.0" : "c * " + x[1], zero(x[0]) ? "0.0" : "s * " + x[0], -1.0), x[2]};
}
V3 rz(const V3& x) {
  return {sum(zero(x[0]) ? "0.0" : "c * " + x[0], zero(x[1]) ? "0.0" : "s * " + x[1], -1.0),
          sum(zero(x[0]) ? "0.0" : "s * " + x[0], zero(x[1]) ? "0.0" : "c * " + x[1]), x[2]};
}

V3 names(const std::string& arr, int i) {
  return {arr + "[" + idx(i) + "][0]", arr + "[" + idx(i) + "][1]", arr + "[" + idx(i) + "][2]"};
}
void assign(CodeWriter& w, const std::string& arr, int i, const V3& e) {
  for (int c = 0; c < 3; ++c) w.line(arr + "[" + idx(i) + "][" + idx(c) + "] = " + e[c] + ";");
}
void add_to(CodeWriter& w, const std::string& arr, int i, const V3& e) {
  for (int c = 0; c < 3; ++c)
    if (!zero(e[c])) w.line(arr + "[" + idx(i) + "][" + idx(c) + "] += " + e[c] + ";");
}

// (yw, yv) = X_i (xw, xv), bound to names (tag: prefix of the temporaries).
void motion_to_body(CodeWriter& w, const Body& b, int i, const V3& xw, const V3& xv, V3& yw, V3& yv,
                    const std::string& tag) {
  const Eigen::Matrix3d RTt = b.R.transpose();
  V3 t = sum(xv, cross(b.p, xw), -1.0);
  if (b.type == JointType::Prismatic) t = sum(t, scaled(cross(b.R.col(2), xw), "q[" + idx(i) + "]"), -1.0);
  t = named(w, tag + "t", t);
  const V3 w1 = named(w, tag + "w", times(RTt, xw));
  const V3 t1 = named(w, tag + "u", times(RTt, t));
  if (b.type == JointType::Revolute) {
    yw = rz_transposed(w1);
    yv = rz_transposed(t1);
  } else {
    yw = w1;
    yv = t1;
  }
}

// (np, fp) = X_i^T (n, f), bound to names.
void force_to_parent(CodeWriter& w, const Body& b, int i, const V3& n, const V3& f, V3& np, V3& fp) {
  V3 n1 = n, f1 = f;
  if (b.type == JointType::Revolute) {
    n1 = named(w, "bn", rz(n));
    f1 = named(w, "bf", rz(f));
  }
  fp = named(w, "pf", times(b.R, f1));
  Eigen::Vector3d r = b.p;
  V3 rxf = cross(r, fp);
  if (b.type == JointType::Prismatic) rxf = sum(rxf, scaled(cross(b.R.col(2), fp), "q[" + idx(i) + "]"));
  np = named(w, "pn", sum(times(b.R, n1), rxf));
}

// I x = (Ib w + h x v, m v - h x w) with the body's constant inertia.
void inertia_times(const Body& b, const V3& xw, const V3& xv, V3& n, V3& f) {
  n = sum(times(b.I, xw), cross(b.h, xv));
  f = sum(times(b.mass * Eigen::Matrix3d::Identity(), xv), cross(b.h, xw), -1.0);
}

// a x b (3-vectors of names).
V3 cross_names(const V3& a, const V3& b) {
  const auto prod = [](const std::string& x, const std::string& y) { return zero(x) || zero(y) ? std::string("0.0") : x + " * " + y; };
  return {sum(prod(a[1], b[2]), prod(a[2], b[1]), -1.0), sum(prod(a[2], b[0]), prod(a[0], b[2]), -1.0),
          sum(prod(a[0], b[1]), prod(a[1], b[0]), -1.0)};
}

// Forward pass, body i: its twist, acceleration (with `a` when with_a; g the base acceleration) and
// force into W, V, AW, AV, FN, FF.
void forward_body(CodeWriter& w, const KinematicTree& t, int i, bool with_a, const V3& g) {
  const V3 z = {"0.0", "0.0", "0.0"};
  const Body& b = t.bodies[static_cast<size_t>(i)];
  const std::string I = idx(i);
  const bool rev = b.type == JointType::Revolute;
  w.line("// link '" + b.link_name + "' (body " + I + "), joint '" + b.joint_name + "'" +
         (b.parent < 0 ? "" : ", parent '" + t.bodies[static_cast<size_t>(b.parent)].link_name + "'"));
  w.open("");
  if (rev) w.line("[[maybe_unused]] const double s = sq[" + I + "], c = cq[" + I + "];");
  V3 vw, vv, aw, av;
  if (b.parent < 0) {
    vw = z;
    vv = z;
    motion_to_body(w, b, i, z, g, aw, av, "a");
  } else {
    motion_to_body(w, b, i, names("W", b.parent), names("V", b.parent), vw, vv, "v");
    motion_to_body(w, b, i, names("AW", b.parent), names("AV", b.parent), aw, av, "a");
  }
  // + s v_i, and the velocity-product term (vel x s) v_i, + s a_i
  const std::string qd = "v[" + I + "]";
  if (rev) {
    vw[2] = sum(vw[2], qd);
  } else {
    vv[2] = sum(vv[2], qd);
  }
  assign(w, "W", i, vw);
  assign(w, "V", i, vv);
  const V3 Wi = names("W", i), Vi = names("V", i);
  // vel x s: revolute (w x e_z, v x e_z) = ((w1, -w0, 0), (v1, -v0, 0)); prismatic (0, w x e_z)
  const V3 wz = {Wi[1], "-" + Wi[0], "0.0"}, vz = {Vi[1], "-" + Vi[0], "0.0"};
  if (rev) {
    aw = sum(aw, scaled(wz, qd));
    av = sum(av, scaled(vz, qd));
  } else {
    av = sum(av, scaled(wz, qd));
  }
  if (with_a) {
    if (rev) {
      aw[2] = sum(aw[2], "a[" + I + "]");
    } else {
      av[2] = sum(av[2], "a[" + I + "]");
    }
  }
  assign(w, "AW", i, aw);
  assign(w, "AV", i, av);
  // f = I acc + vel x* (I vel)
  V3 hn, hf, in, inf;
  inertia_times(b, Wi, Vi, hn, hf);
  hn = named(w, "hn", hn);
  hf = named(w, "hf", hf);
  inertia_times(b, names("AW", i), names("AV", i), in, inf);
  assign(w, "FN", i, sum(sum(in, cross_names(Wi, hn)), cross_names(Vi, hf)));
  assign(w, "FF", i, sum(inf, cross_names(Wi, hf)));
  w.close();
}

// Backward pass, body i: its torque into out, its force added to its parent's.
void backward_body(CodeWriter& w, const KinematicTree& t, int i, bool with_a, const std::string& out) {
  const Body& b = t.bodies[static_cast<size_t>(i)];
  const std::string I = idx(i);
  const bool rev = b.type == JointType::Revolute;
  const std::string arm = with_a && b.armature != 0.0 ? " + " + lit(b.armature) + " * a[" + I + "]" : "";
  w.line(out + "[" + I + "] = " + (rev ? "FN[" : "FF[") + I + "][2]" + arm + ";  // link '" + b.link_name + "'");
  if (b.parent < 0) return;
  w.open("");
  if (rev) w.line("[[maybe_unused]] const double s = sq[" + I + "], c = cq[" + I + "];");
  V3 np, fp;
  force_to_parent(w, b, i, names("FN", i), names("FF", i), np, fp);
  add_to(w, "FN", b.parent, np);
  add_to(w, "FF", b.parent, fp);
  w.close();
}

}  // namespace

namespace passes {

void local_frame_rnea(CodeWriter& w, const KinematicTree& t, bool with_a, const std::string& out) {
  const int n = t.size();
  bool any_revolute = false;
  for (const Body& b : t.bodies) any_revolute = any_revolute || b.type == JointType::Revolute;
  if (any_revolute) {
    w.line("double sq[kNv], cq[kNv];");
    w.line("rbd::sincos_array<kNv>(q.data(), sq, cq);");
  }
  w.line("// body-frame twist (w, v), acceleration (aw, av) and force (fn, ff) of every body");
  w.line("double W[kNumBodies][3], V[kNumBodies][3], AW[kNumBodies][3], AV[kNumBodies][3], FN[kNumBodies][3], FF[kNumBodies][3];");
  V3 g;
  for (int c = 0; c < 3; ++c) g[c] = lit(-t.gravity[c]);
  for (int i = 0; i < n; ++i) forward_body(w, t, i, with_a, g);
  w.line("// leaves first: tau_i = s_i . F_i, F_parent += X_i^T F_i");
  for (int i = n - 1; i >= 0; --i) backward_body(w, t, i, with_a, out);
}

}  // namespace passes
}  // namespace codegen
