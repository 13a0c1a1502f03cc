// Emits src/lane_passes.hpp: the passes of the dynamics derivatives (and of the fused node routine) in
// body lanes (runtime/rbd/lanes.hpp): every per-body quantity is stored structure-of-arrays, W bodies
// per SIMD pack (--lane-width: 8 where the ISA has AVX-512, else 4), so that the work that is not a
// recursion along the tree runs on W bodies at once, and the O(n^2) entries of M, d tau/dq, d tau/dv and
// dg/dq are computed a column (all rows) at a time.
//
// The formulas are those of emit_derivatives.cpp (Carpentier & Mansard, world coordinates); this file
// only decides how they are laid out. A column j of a matrix of pairings has, per row r, one of a few
// cases known at generation time (r in the subtree of j, r a strict ancestor of j, unrelated, or a
// padding lane): the generator emits each case's lane-wise expression once per pack and blends them
// with constant masks, so a chain needs no blend at all in most packs.
#include <algorithm>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "emitters.hpp"

namespace codegen {
namespace lanes_emit {

// The tree and the width of the packs (rbd::lanes::kWidth of the target ISA) the passes are written for.
struct LaneTree {
  const KinematicTree& tree;
  int W;  // lanes per pack
  const std::vector<Body>& bodies = tree.bodies;
  const Eigen::Vector3d& gravity = tree.gravity;
  int size() const { return tree.size(); }
  bool supports(int a, int b) const { return tree.supports(a, b); }
};

int packs(const LaneTree& t) { return (t.size() + t.W - 1) / t.W; }

// The expression of pack k of a column whose lanes have the given cases (-1: zero; -2: padding, don't care).
std::string case_select(const std::vector<int>& lane_case, const std::vector<std::string>& exprs) {
  std::vector<int> present;
  for (int c : lane_case)
    if (c != -2 && std::find(present.begin(), present.end(), c) == present.end()) present.push_back(c);
  if (present.empty()) return "lanes::Pack{}";
  const auto expr = [&](int c) { return c < 0 ? std::string("lanes::Pack{}") : exprs[static_cast<size_t>(c)]; };
  // The last case present is the fall-through; every other one is selected by its mask.
  std::string out = expr(present.back());
  for (int k = static_cast<int>(present.size()) - 2; k >= 0; --k) {
    std::string mask;
    for (size_t l = 0; l < lane_case.size(); ++l) mask += std::string(l ? ", " : "") + (lane_case[l] == present[static_cast<size_t>(k)] ? "-1" : "0");
    out = "lanes::select(lanes::Mask{" + mask + "}, " + expr(present[static_cast<size_t>(k)]) + ", " + out + ")";
  }
  return out;
}

// Per row r of column j: the index of the case, from a classifier (r, j) -> case (-1 zero).
template <class F>
std::vector<int> column_cases(const LaneTree& t, int j, int pack, F classify) {
  std::vector<int> c(static_cast<size_t>(t.W));
  for (int l = 0; l < t.W; ++l) {
    const int r = t.W * pack + l;
    c[static_cast<size_t>(l)] = r < t.size() ? classify(r, j) : -2;
  }
  return c;
}

// Lower (r in the subtree of j, j itself included) = 0, upper (r a strict ancestor of j) = 1, else zero.
int tree_case(const LaneTree& t, int r, int j) {
  if (t.supports(j, r)) return 0;
  if (t.supports(r, j)) return 1;
  return -1;
}

std::string pack_of(const std::string& arr, int k) { return arr + "[" + idx(k) + "]"; }

std::string lane_constants(const LaneTree& t, int k, const std::function<double(const Body&)>& f) {
  std::string s;
  for (int l = 0; l < t.W; ++l) {
    const int i = t.W * k + l;
    s += std::string(l ? ", " : "") + lit(i < t.size() ? f(t.bodies[static_cast<size_t>(i)]) : 0.0);
  }
  return "lanes::Pack{" + s + "}";
}

// A constant mask from the body index (padding lanes copy the last body's value, so that a uniform pack
// stays uniform).
std::string mask_of_index(const LaneTree& t, int k, const std::function<bool(int)>& f) {
  std::string s;
  for (int l = 0; l < t.W; ++l) s += std::string(l ? ", " : "") + (f(std::min(t.W * k + l, t.size() - 1)) ? "-1" : "0");
  return "lanes::Mask{" + s + "}";
}
std::string mask_of(const LaneTree& t, int k, const std::function<bool(const Body&)>& f) {
  return mask_of_index(t, k, [&](int i) { return f(t.bodies[static_cast<size_t>(i)]); });
}

std::string body_label(const LaneTree& t, int i) {
  const Body& b = t.bodies[static_cast<size_t>(i)];
  return "// link '" + b.link_name + "' (body " + idx(i) + ")";
}

void emit_constants(CodeWriter& w, const LaneTree& t) {
  const int P = packs(t);
  w.line("static_assert(lanes::kWidth == " + idx(t.W) + ", \"these passes are written for packs of " + idx(t.W) +
         " lanes (robot-codegen --lane-width): the build's ISA test and rbd/lanes.hpp disagree\");");
  w.line("inline constexpr int kPacks = " + idx(P) + ";  // " + idx(t.size()) + " bodies; body i in lane i % " + idx(t.W) + " of pack i / " + idx(t.W));
  w.line();
  w.line("// Body inertias in the body frames (merged fixed links included), one lane per body, padding lanes");
  w.line("// zero: mass, first moment m c, rotational inertia about the body origin (XX YY ZZ XY XZ YZ).");
  w.open("inline constexpr lanes::Inertia kBodyInertia[kPacks] =");
  for (int k = 0; k < P; ++k) {
    std::vector<std::function<double(const Body&)>> comps = {
        [](const Body& b) { return b.mass; },    [](const Body& b) { return b.h.x(); },
        [](const Body& b) { return b.h.y(); },   [](const Body& b) { return b.h.z(); },
        [](const Body& b) { return b.I(0, 0); }, [](const Body& b) { return b.I(1, 1); },
        [](const Body& b) { return b.I(2, 2); }, [](const Body& b) { return b.I(0, 1); },
        [](const Body& b) { return b.I(0, 2); }, [](const Body& b) { return b.I(1, 2); }};
    std::string names;
    for (int l = 0; l < t.W && t.W * k + l < t.size(); ++l) names += std::string(l ? ", " : "") + "'" + t.bodies[static_cast<size_t>(t.W * k + l)].link_name + "'";
    w.line("// " + names);
    w.line("{{");
    for (size_t c = 0; c < comps.size(); ++c) w.line("  " + lane_constants(t, k, comps[c]) + ",");
    w.line("}},");
  }
  w.close("};");
  w.line();
}

void emit_struct(CodeWriter& w) {
  w.line("// Everything the passes below share, per body in lanes (world coordinates, Pluecker at the origin).");
  w.open("struct LanePass");
  w.line("Kinematics k;                          // world poses (the scalar passes: end effector, gravity)");
  w.line("lanes::Rotation R[kPacks];             // body rotations");
  w.line("lanes::Vec3 p[kPacks];                 // body origins");
  w.line("lanes::Spatial s[kPacks];              // joint axes");
  w.line("lanes::Inertia Y[kPacks], Yc[kPacks];  // body and composite (subtree) inertias");
  w.line("lanes::Inertia Vc[kPacks];             // composite inertia rates (d/dt Y summed over the subtree)");
  w.line("lanes::Spatial vel[kPacks], sd[kPacks], acc[kPacks];  // twists, vel x s, accelerations");
  w.line("lanes::Spatial h[kPacks];              // composite momenta");
  w.line("lanes::Spatial F[kPacks];              // body forces; after the joint accelerations: composite forces");
  w.line("lanes::Spatial m[kPacks];              // Yc s: the columns of M in force form");
  w.line("lanes::Spatial pv[kPacks];             // Vc s - s x* h (velocity_partials)");
  w.close("};");
  w.line();
}

std::string parent_of(const LaneTree& t, int i) { return idx(t.bodies[static_cast<size_t>(i)].parent); }
bool is_root(const LaneTree& t, int i) { return t.bodies[static_cast<size_t>(i)].parent < 0; }
int parent(const LaneTree& t, int i) { return t.bodies[static_cast<size_t>(i)].parent; }

// Pack k holds a chain: the body of every lane after the first is the child of the previous lane's.
bool chain_pack(const LaneTree& t, int k) {
  for (int i = t.W * k + 1; i < std::min(t.W * k + t.W, t.size()); ++i)
    if (parent(t, i) != i - 1) return false;
  return true;
}

std::string pack_bodies(const LaneTree& t, int k) {
  std::string s;
  for (int i = t.W * k; i < std::min(t.W * k + t.W, t.size()); ++i) s += std::string(s.empty() ? "" : ", ") + "'" + t.bodies[static_cast<size_t>(i)].link_name + "'";
  return s;
}

// Root to leaves, in place: arr holds y on entry and x_i = x_parent + y_i (x_root = base + y_root) on exit.
// A chain pack is one prefix scan after its first body has received its parent's value.
void emit_prefix(CodeWriter& w, const LaneTree& t, const std::string& arr, const std::string& base) {
  for (int k = 0; k < packs(t); ++k) {
    const auto add_parent = [&](int i) {
      if (is_root(t, i)) {
        if (!base.empty()) w.line("lanes::add_value(" + arr + ", " + idx(i) + ", " + base + ");");
      } else {
        w.line("lanes::add_lane(" + arr + ", " + idx(i) + ", " + arr + ", " + parent_of(t, i) + ");");
      }
    };
    if (chain_pack(t, k)) {
      add_parent(t.W * k);
      w.line("lanes::prefix_sums(" + pack_of(arr, k) + ");  // " + pack_bodies(t, k) + ": a chain");
    } else {
      w.line("// " + pack_bodies(t, k) + ": body by body");
      for (int i = t.W * k; i < std::min(t.W * k + t.W, t.size()); ++i) add_parent(i);
    }
  }
}

// Leaves to root, in place: x_i = sum of x over the subtree of i, for every array in arrs (padding lanes zero).
void emit_suffix(CodeWriter& w, const LaneTree& t, const std::vector<std::string>& arrs) {
  const auto add = [&](int p, int i) {
    std::string l;
    for (const auto& a : arrs) l += std::string(l.empty() ? "" : " ") + "lanes::add_lane(" + a + ", " + idx(p) + ", " + a + ", " + idx(i) + ");";
    w.line(l);
  };
  for (int k = packs(t) - 1; k >= 0; --k) {
    const int first = t.W * k, end = std::min(t.W * k + t.W, t.size());
    for (int c = t.size() - 1; c >= end; --c)
      if (parent(t, c) >= first && parent(t, c) < end) add(parent(t, c), c);
    if (chain_pack(t, k)) {
      std::string l;
      for (const auto& a : arrs) l += std::string(l.empty() ? "" : " ") + "lanes::suffix_sums(" + pack_of(a, k) + ");";
      w.line(l + "  // " + pack_bodies(t, k) + ": a chain");
    } else {
      for (int i = end - 1; i >= first; --i)
        if (parent(t, i) >= first) add(parent(t, i), i);
    }
  }
}

// poses, axes, inertias, velocities, accelerations (zero joint acceleration, or `a`), momenta, forces and
// the composite inertias, inertia rates and momenta.
// Poses (the scalar pass of model_detail.hpp) into the lanes, joint axes and world inertias.
void emit_placements(CodeWriter& w, const LaneTree& t) {
  const int n = t.size(), P = packs(t);
  w.line("// World poses into the lanes, joint axes s = (a, p x a) (revolute) or (0, a) (prismatic), world inertias Y.");
  w.open("RBD_INLINE void placements(const VectorQ& q, LanePass& d) noexcept");
  w.line("poses(q, d.k);");
  for (int k = 0; k < P; ++k)
    w.line("lanes::gather_poses(d.R[" + idx(k) + "], d.p[" + idx(k) + "], d.k.R, d.k.p, " + idx(t.W * k) + ", " + idx(std::min(t.W, n - t.W * k)) + ");");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    w.line("d.s[" + K + "] = lanes::joint_axes(d.R[" + K + "], d.p[" + K + "], " +
           mask_of(t, k, [](const Body& b) { return b.type == JointType::Revolute; }) + ");");
    w.line("lanes::to_world(kBodyInertia[" + K + "], d.R[" + K + "], d.p[" + K + "], d.Y[" + K + "]);");
  }
  w.close();
  w.line();
  w.line("// The composite inertias Yc (subtree sums of Y) alone: what the joint-space inertia matrix needs.");
  w.open("RBD_INLINE void composite_inertias(const VectorQ& q, LanePass& d) noexcept");
  w.line("placements(q, d);");
  for (int k = 0; k < P; ++k) w.line("d.Yc[" + idx(k) + "] = d.Y[" + idx(k) + "];");
  emit_suffix(w, t, {"d.Yc"});
  w.close();
  w.line();
}

void emit_forward(CodeWriter& w, const LaneTree& t, bool with_a) {
  const int P = packs(t);
  w.line(std::string("// The forward pass") + (with_a ? " at the joint accelerations a" : " at zero joint acceleration") + ":");
  w.line(std::string("// vel_i = vel_p + s_i v_i, sd_i = vel_i x s_i, acc_i = acc_p + ") + (with_a ? "s_i a_i + " : "") +
         "sd_i v_i (acc_base = -g), h_i = Y_i vel_i,");
  w.line(std::string("// F_i = Y_i acc_i + vel_i x* h_i, then Yc, Vc (inertia rates) and h") + (with_a ? ", F" : "") + " summed over the subtrees.");
  w.open(std::string("RBD_INLINE void forward_pass(const VectorQ& q, const VectorQ& v, ") + (with_a ? "const VectorQ& a, " : "") +
         "LanePass& d) noexcept");
  w.line("placements(q, d);");
  w.line("lanes::Pack vq[kPacks];");
  w.line("lanes::load(vq, v.data(), kNv);");
  if (with_a) {
    w.line("lanes::Pack aq[kPacks];");
    w.line("lanes::load(aq, a.data(), kNv);");
  }
  w.line("// velocities, root first");
  for (int k = 0; k < P; ++k) w.line("d.vel[" + idx(k) + "] = d.s[" + idx(k) + "] * vq[" + idx(k) + "];");
  emit_prefix(w, t, "d.vel", "");
  for (int k = 0; k < P; ++k) w.line("d.sd[" + idx(k) + "] = lanes::cross_motion(d.vel[" + idx(k) + "], d.s[" + idx(k) + "]);");
  w.line("// accelerations, root first");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    w.line("d.acc[" + K + "] = d.sd[" + K + "] * vq[" + K + "]" + (with_a ? " + d.s[" + K + "] * aq[" + K + "]" : "") + ";");
  }
  emit_prefix(w, t, "d.acc", "kBaseAcceleration");
  w.line("// momenta, forces, inertia rates: all bodies at once");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    w.line("d.h[" + K + "] = d.Y[" + K + "] * d.vel[" + K + "];");
    w.line("d.F[" + K + "] = d.Y[" + K + "] * d.acc[" + K + "] + lanes::cross_force(d.vel[" + K + "], d.h[" + K + "]);");
    w.line("lanes::variation(d.Y[" + K + "], d.vel[" + K + "], d.Vc[" + K + "]);");
    w.line("d.Yc[" + K + "] = d.Y[" + K + "];");
  }
  w.line(std::string("// composite sums over the subtrees, leaves first") + (with_a ? " (F too)" : ""));
  if (with_a) {
    emit_suffix(w, t, {"d.Yc", "d.Vc", "d.h", "d.F"});
  } else {
    emit_suffix(w, t, {"d.Yc", "d.Vc", "d.h"});
  }
  w.close();
  w.line();
}

// Composite sums of F (the forces of the subtrees).
void emit_force_sums(CodeWriter& w, const LaneTree& t, const std::string& arr) { emit_suffix(w, t, {arr}); }

// M (armature on the diagonal) and the bias torques nle = s . F (composite, at zero acceleration).
void emit_mass_matrix(CodeWriter& w, const LaneTree& t) {
  const int n = t.size(), P = packs(t);
  w.line("// M_rj = s_j . m_r for r in the subtree of j, s_r . m_j for r a strict ancestor (m = Yc s), zero");
  w.line("// across branches; the armature on the diagonal (Yc from composite_inertias or forward_pass).");
  w.open("RBD_INLINE void mass_matrix(LanePass& d, MatrixQ& M) noexcept");
  for (int k = 0; k < P; ++k) w.line("d.m[" + idx(k) + "] = d.Yc[" + idx(k) + "] * d.s[" + idx(k) + "];");
  for (int j = 0; j < n; ++j) {
    const std::string J = idx(j);
    w.open("");
    w.line(body_label(t, j) + ": column " + J);
    bool any_upper = false;
    for (int r = 0; r < n; ++r) any_upper = any_upper || tree_case(t, r, j) == 1;
    w.line("const lanes::Row<6> sj = lanes::row(d.s, " + J + ")" + (any_upper ? ", mj = lanes::row(d.m, " + J + ")" : "") + ";");
    w.line("lanes::Pack col[kPacks];");
    for (int k = 0; k < P; ++k) {
      const auto c = column_cases(t, j, k, [&](int r, int jj) { return tree_case(t, r, jj); });
      w.line("col[" + idx(k) + "] = " + case_select(c, {"lanes::pair(sj, d.m[" + idx(k) + "])", "lanes::pair(mj, d.s[" + idx(k) + "])"}) + ";");
    }
    w.line("lanes::store(&M(0, " + J + "), col, kNv);");
    const double arm = t.bodies[static_cast<size_t>(j)].armature;
    if (arm != 0.0) w.line("M(" + J + ", " + J + ") += " + lit(arm) + ";");
    w.close();
  }
  w.close();
  w.line();
  w.line("// nle_j = s_j . Fc_j (packs), Fc the subtree sums of the body forces of a forward_pass at zero joint acceleration.");
  w.open("RBD_INLINE void bias_torques(const LanePass& d, lanes::Pack (&nle)[kPacks]) noexcept");
  w.line("lanes::Spatial Fc[kPacks];");
  for (int k = 0; k < P; ++k) w.line("Fc[" + idx(k) + "] = d.F[" + idx(k) + "];");
  emit_force_sums(w, t, "Fc");
  for (int k = 0; k < P; ++k) w.line("nle[" + idx(k) + "] = lanes::dot(d.s[" + idx(k) + "], Fc[" + idx(k) + "]);");
  w.close();
  w.line();
}

// Whether a row of pack k lies in the subtree of j (a column of N = L^-1 or of M's lower triangle there).
bool subtree_in_pack(const LaneTree& t, int j, int k) {
  for (int r = t.W * k; r < std::min(t.W * k + t.W, t.size()); ++r)
    if (t.supports(j, r)) return true;
  return false;
}

// M's lower triangle into scalars H[r][j] (r in the subtree of j, armature on the diagonal), from its
// columns s_j . m_r as packs, then the tree-sparse L^T D L in place (model_detail.hpp's emit_ltdl).
void emit_lower_ltdl(CodeWriter& w, const LaneTree& t) {
  const int n = t.size();
  w.line("double H[kNv][kNv];  // lower triangle, rows in the subtree of the column only");
  for (int j = 0; j < n; ++j) {
    const std::string J = idx(j);
    w.open("");
    w.line(body_label(t, j) + ": column " + J);
    w.line("const lanes::Row<6> sj = lanes::row(d.s, " + J + ");");
    for (int k = 0; k < packs(t); ++k) {
      if (!subtree_in_pack(t, j, k)) continue;
      w.line("const lanes::Pack c" + idx(k) + " = lanes::pair(sj, d.m[" + idx(k) + "]);");
      for (int r = t.W * k; r < std::min(t.W * k + t.W, n); ++r) {
        if (!t.supports(j, r)) continue;
        const double arm = r == j ? t.bodies[static_cast<size_t>(j)].armature : 0.0;
        w.line("H[" + idx(r) + "][" + J + "] = c" + idx(k) + "[" + idx(r - t.W * k) + "]" + (arm != 0.0 ? " + " + lit(arm) : "") + ";");
      }
    }
    w.close();
  }
  w.line("double Dinv[kNv];");
  for (int k = n - 1; k >= 0; --k) {
    const std::string K = idx(k);
    w.line("Dinv[" + K + "] = 1.0 / H[" + K + "][" + K + "];");
    for (int i = t.tree.parent(k); i >= 0; i = t.tree.parent(i)) {
      const std::string I = idx(i);
      w.open("");
      w.line("const double a = H[" + K + "][" + I + "] * Dinv[" + K + "];");
      for (int j = i; j >= 0; j = t.tree.parent(j)) w.line("H[" + I + "][" + idx(j) + "] -= a * H[" + K + "][" + idx(j) + "];");
      w.line("H[" + K + "][" + I + "] = a;");
      w.close();
    }
  }
}

// N = L^-1 by columns (packs), leaves first, from N L = I: N_j = e_j - sum over the strict subtree of
// j of L_mj N_m (the child last: the latest value ends the chain). nz[j][k]: pack k of N_j not zero.
void emit_inverse_factor(CodeWriter& w, const LaneTree& t, std::vector<std::vector<bool>>& nz) {
  const int n = t.size(), P = packs(t);
  nz.assign(static_cast<size_t>(n), std::vector<bool>(static_cast<size_t>(P), false));
  w.line("lanes::Pack N[kNv][kPacks];  // N = L^-1, column j in packs");
  for (int j = n - 1; j >= 0; --j) {
    for (int k = 0; k < P; ++k) {
      nz[static_cast<size_t>(j)][static_cast<size_t>(k)] = subtree_in_pack(t, j, k);
      std::string e = j / t.W == k ? lane_constants(t, k, [&](const Body& b) { return &b == &t.bodies[static_cast<size_t>(j)] ? 1.0 : 0.0; })
                                   : std::string("lanes::Pack{}");
      for (int m = n - 1; m > j; --m)
        if (t.supports(j, m) && nz[static_cast<size_t>(m)][static_cast<size_t>(k)])
          e += " - H[" + idx(m) + "][" + idx(j) + "] * N[" + idx(m) + "][" + idx(k) + "]";
      w.line("N[" + idx(j) + "][" + idx(k) + "] = " + e + ";");
    }
  }
}

// M^-1 = N D^-1 N^T by columns: column j sums (N_k N_jk) Dinv_k over the path of j, leaves first (the
// root's Dinv, the last of the factorisation, last). Entry (i, j) and entry (j, i) are then the same
// rounded products (N_ik N_jk) times Dinv_k added in the same order (a k off the other path adds an
// exact zero first), so M^-1 is exactly symmetric.
void emit_inverse_products(CodeWriter& w, const LaneTree& t, const std::vector<std::vector<bool>>& nz) {
  const int n = t.size(), P = packs(t);
  std::vector<int> path;
  for (int j = 0; j < n; ++j) {
    path.clear();
    for (int m = j; m >= 0; m = t.tree.parent(m)) path.push_back(m);  // j first, the root last
    for (int p = 0; p < P; ++p) {
      std::string e = "lanes::Pack{}";  // every sum from zero: the same operations in every column
      for (int k : path) {
        if (!nz[static_cast<size_t>(k)][static_cast<size_t>(p)]) continue;
        e += std::string(" + N[") + idx(k) + "][" + idx(p) + "] * lanes::splat<" + idx(j % t.W) + ">(N[" + idx(k) +
             "][" + idx(j / t.W) + "]) * Dinv[" + idx(k) + "]";
      }
      w.line("Mi[" + idx(j) + "][" + idx(p) + "] = " + e + ";");
    }
  }
}

// M^-1 as columns of packs, with d.m = Yc s (what velocity_partials reads).
void emit_inverse_inertia(CodeWriter& w, const LaneTree& t) {
  w.line("// M^-1 in columns of packs, from the lower triangle of M (M_rj = s_j . m_r for r in the subtree of j,");
  w.line("// m = Yc s, kept in d) factorised M = L^T D L on scalars (the tree-sparse LTDL, RBDA 6.5); then on packs");
  w.line("// N = L^-1 (the same sparsity) by columns, leaves first (from N L = I):");
  w.line("//   N_j = e_j - sum_{m in the strict subtree of j} L_mj N_m,");
  w.line("// M^-1 = N D^-1 N^T: column j = sum over the path of j, leaves first, of (N_k N_jk) Dinv_k (exactly symmetric).");
  w.open("RBD_INLINE void inverse_inertia(LanePass& d, lanes::Pack (&Mi)[kNv][kPacks]) noexcept");
  for (int k = 0; k < packs(t); ++k) w.line("d.m[" + idx(k) + "] = d.Yc[" + idx(k) + "] * d.s[" + idx(k) + "];");
  emit_lower_ltdl(w, t);
  std::vector<std::vector<bool>> nz;
  emit_inverse_factor(w, t, nz);
  emit_inverse_products(w, t, nz);
  w.close();
  w.line();
}

void emit_joint_accelerations(CodeWriter& w, const LaneTree& t) {
  const int P = packs(t);
  w.line("// The joint accelerations added to the zero-acceleration pass: da_i = da_p + s_i ddq_i,");
  w.line("// acc_i += da_i, F_i += Y_i da_i; then F summed over the subtrees.");
  w.open("RBD_INLINE void add_joint_accelerations(LanePass& d, const lanes::Pack (&ddqq)[kPacks]) noexcept");
  w.line("lanes::Spatial da[kPacks];");
  for (int k = 0; k < P; ++k) w.line("da[" + idx(k) + "] = d.s[" + idx(k) + "] * ddqq[" + idx(k) + "];");
  emit_prefix(w, t, "da", "");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    w.line("d.acc[" + K + "] += da[" + K + "];");
    w.line("d.F[" + K + "] += d.Y[" + K + "] * da[" + K + "];");
  }
  emit_force_sums(w, t, "d.F");
  w.close();
  w.line();
}

// Whether column j of a pairing matrix has a row r that is a strict ancestor of j.
bool any_upper(const LaneTree& t, int j) {
  for (int r = 0; r < t.size(); ++r)
    if (tree_case(t, r, j) == 1) return true;
  return false;
}

// The column loop of velocity_partials and position_partials: column j reads the rows `rows` (name, array) of
// its own joint and, where a row is a strict ancestor of j, the row `upper`j of the array `upper`; then
// out[j][k] = subtree(K) for the rows in the subtree of j, lanes::pair(<upper>j, d.s[K]) for its ancestors.
void emit_partial_columns(CodeWriter& w, const LaneTree& t, const std::string& out,
                          const std::vector<std::pair<std::string, std::string>>& rows, const std::string& upper,
                          const std::function<std::string(const std::string&)>& subtree) {
  for (int j = 0; j < t.size(); ++j) {
    const std::string J = idx(j);
    w.open("");
    w.line(body_label(t, j) + ": column " + J);
    std::string decl = "const lanes::Row<6> ";
    for (std::size_t r = 0; r < rows.size(); ++r)
      decl += (r ? ", " : "") + rows[r].first + " = lanes::row(" + rows[r].second + ", " + J + ")";
    w.line(decl + ";");
    if (any_upper(t, j)) w.line("const lanes::Row<6> " + upper + "j = lanes::row(" + upper + ", " + J + ");");
    for (int k = 0; k < packs(t); ++k) {
      const std::string K = idx(k);
      const auto c = column_cases(t, j, k, [&](int r, int jj) { return tree_case(t, r, jj); });
      w.line(out + "[" + J + "][" + K + "] = " + case_select(c, {subtree(K), "lanes::pair(" + upper + "j, d.s[" + K + "])"}) + ";");
    }
    w.close();
  }
}

// d tau/dv (columns of packs) from the composite quantities; pv kept in d for position_partials. It does not
// depend on the joint accelerations: forward_dynamics_derivatives runs it while M is being factorised.
void emit_velocity_partials(CodeWriter& w, const LaneTree& t) {
  const int P = packs(t);
  w.open("RBD_INLINE void velocity_partials(LanePass& d, bool with_m, lanes::Pack (&dv)[kNv][kPacks]) noexcept");
  w.line("lanes::Spatial wv[kPacks];");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    w.open("");
    w.line("const lanes::Spatial& s = d.s[" + K + "];");
    w.line("if (with_m) d.m[" + K + "] = d.Yc[" + K + "] * s;");
    w.line("const lanes::Spatial Vs = d.Vc[" + K + "] * s, sh = lanes::cross_force(s, d.h[" + K + "]);");
    w.line("d.pv[" + K + "] = Vs - sh;");
    w.line("wv[" + K + "] = sh + Vs + d.Yc[" + K + "] * d.sd[" + K + "] * 2.0;");
    w.close();
  }
  emit_partial_columns(w, t, "dv", {{"sj", "d.s"}, {"sdj", "d.sd"}}, "wv", [](const std::string& K) {
    return "lanes::pair(sj, d.pv[" + K + "]) + 2.0 * lanes::pair(sdj, d.m[" + K + "])";
  });
  w.close();
  w.line();
}

// d tau/dq (columns of packs) at the accelerations and composite forces in d, after velocity_partials.
void emit_position_partials(CodeWriter& w, const LaneTree& t) {
  const int P = packs(t);
  w.open("RBD_INLINE void position_partials(const LanePass& d, lanes::Pack (&dq)[kNv][kPacks]) noexcept");
  w.line("lanes::Spatial alpha[kPacks], wq[kPacks];");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    w.open("");
    w.line("const lanes::Spatial& s = d.s[" + K + "];");
    w.line("alpha[" + K + "] = -(lanes::cross_motion(s, d.acc[" + K + "]) + lanes::cross_motion(d.sd[" + K + "], d.vel[" + K + "]));");
    w.line("wq[" + K + "] = lanes::cross_force(s, d.F[" + K + "]) + lanes::cross_force(d.sd[" + K + "], d.h[" + K + "]) + d.Vc[" + K +
           "] * d.sd[" + K + "] + d.Yc[" + K + "] * alpha[" + K + "];");
    w.close();
  }
  emit_partial_columns(w, t, "dq", {{"sdj", "d.sd"}, {"aj", "alpha"}}, "wq", [](const std::string& K) {
    return "lanes::pair(sdj, d.pv[" + K + "]) + lanes::pair(aj, d.m[" + K + "])";
  });
  w.close();
  w.line();
}

// d tau/dq and d tau/dv as columns of packs, from the composite quantities (emit_derivatives.cpp).
void emit_torque_partials(CodeWriter& w, const LaneTree& t) {
  w.line("// d tau/dq and d tau/dv (columns of packs) from the composite quantities, F composite (emit_derivatives.cpp):");
  w.line("//   r in the subtree of j:  dq_rj = sd_j . pv_r + alpha_j . m_r,   dv_rj = s_j . pv_r + 2 sd_j . m_r,");
  w.line("//   r a strict ancestor:     dq_rj = s_r . wq_j,                    dv_rj = s_r . wv_j,");
  w.line("// alpha_i = -(s_i x acc_p + sd_i x vel_p) = -(s_i x acc_i + sd_i x vel_i) (the terms of joint i cancel:");
  w.line("// s x sd + sd x s = 0), pv = Vc s - s x* h, wq = s x* F + sd x* h + Vc sd + Yc alpha,");
  w.line("// wv = s x* h + Vc s + 2 Yc sd, m = Yc s (set by mass_matrix when with_m is false).");
  w.line("// velocity_partials (d tau/dv, pv) needs no accelerations, position_partials (d tau/dq) does.");
  emit_velocity_partials(w, t);
  emit_position_partials(w, t);
  w.open("RBD_INLINE void torque_partials(LanePass& d, bool with_m, lanes::Pack (&dq)[kNv][kPacks], lanes::Pack (&dv)[kNv][kPacks]) noexcept");
  w.line("velocity_partials(d, with_m, dv);");
  w.line("position_partials(d, dq);");
  w.close();
  w.line();
}

bool revolute(const LaneTree& t, int i) { return t.bodies[static_cast<size_t>(i)].type == JointType::Revolute; }

// Pack k of gravity_terms: joint axes a, first moments r and their products with g (lanes), g itself.
void emit_gravity_pack(CodeWriter& w, const LaneTree& t, int k, bool any_prismatic) {
  const std::string K = idx(k);
  w.open("");
  w.line("const lanes::Rotation& R = d.R[" + K + "];");
  w.line("const lanes::Inertia& Y = d.Yc[" + K + "];");
  w.line("a[" + K + "] = {{R.c[2], R.c[5], R.c[8]}};");
  w.line("for (int c = 0; c < 3; ++c) r[" + K + "].c[c] = Y.c[lanes::kH + c] - Y.c[lanes::kM] * d.p[" + K + "].c[c];");
  w.line("const lanes::Vec3 u = lanes::cross(r[" + K + "], gv);");
  w.line("axu[" + K + "] = lanes::cross(a[" + K + "], u);");
  w.line("ar[" + K + "].c[0] = lanes::dot(a[" + K + "], r[" + K + "]);");
  w.line("rg[" + K + "].c[0] = lanes::dot(r[" + K + "], gv);");
  w.line("ag[" + K + "].c[0] = lanes::dot(a[" + K + "], gv);");
  if (any_prismatic) w.line("axg[" + K + "] = lanes::cross(a[" + K + "], gv);");
  w.line("gp[" + K + "] = lanes::select(" + mask_of(t, k, [](const Body& b) { return b.type == JointType::Revolute; }) +
         ", -lanes::dot(a[" + K + "], u), -Y.c[lanes::kM] * ag[" + K + "].c[0]);");
  w.close();
}

// Column j of dg/dq, one case per row (i in the subtree of j / i a strict ancestor / neither).
void emit_gravity_column(CodeWriter& w, const LaneTree& t, int j) {
  const int P = packs(t);
  const auto rev = [&](int i) { return revolute(t, i); };
  const std::string J = idx(j);
  w.open("");
  w.line(body_label(t, j) + ": column " + J);
  std::vector<std::vector<int>> cases;
  bool used[3] = {false, false, false};
  for (int k = 0; k < P; ++k) {
    cases.push_back(column_cases(t, j, k, [&](int i, int jj) {
      if (t.supports(jj, i)) return rev(jj) ? (rev(i) ? 0 : 1) : -1;
      if (t.supports(i, jj)) return rev(i) ? 2 : -1;
      return -1;
    }));
    for (int c : cases.back())
      if (c >= 0) used[c] = true;
  }
  const bool need_aj = used[0] || used[1] || (used[2] && rev(j));
  if (need_aj) w.line("const lanes::Row<3> aj = lanes::row(a, " + J + ");");
  if (used[2] && rev(j)) w.line("const lanes::Row<3> rj = lanes::row(r, " + J + ");");
  if (used[0] || (used[2] && rev(j))) w.line("const double agj = lanes::get(ag, " + J + ", 0);");
  if (used[2] && rev(j)) w.line("const double rgj = lanes::get(rg, " + J + ", 0);");
  if (used[2] && !rev(j)) w.line("const lanes::Row<3> axgj = lanes::row(axg, " + J + ");");
  w.line("lanes::Pack col[kPacks];");
  for (int k = 0; k < P; ++k) {
    const std::string K = idx(k);
    const std::string upper = rev(j) ? "-(lanes::pair(rj, a[" + K + "]) * agj - lanes::pair(aj, a[" + K + "]) * rgj)"
                                     : "-lanes::get(d.Yc, " + J + ", lanes::kM) * lanes::pair(axgj, a[" + K + "])";
    w.line("col[" + K + "] = " +
           case_select(cases[static_cast<size_t>(k)],
                       {"-(lanes::pair(aj, axu[" + K + "]) + ar[" + K + "].c[0] * agj - lanes::pair(aj, a[" + K + "]) * rg[" + K + "].c[0])",
                        "-d.Yc[" + K + "].c[lanes::kM] * lanes::pair(aj, axg[" + K + "])", upper}) +
           ";");
  }
  w.line("lanes::store(&dg_dq(0, " + J + "), col, kNv);");
  w.close();
}

// g and dg/dq from the composite first moments (the formulas of emit_passes.cpp's gravity_moments and
// gravity_jacobian): r_i = Yc_i.h - Yc_i.m o_i (subtree first moment about the joint origin), a_i the
// joint axis, M_i = Yc_i.m the subtree mass.
void emit_gravity(CodeWriter& w, const LaneTree& t) {
  const int n = t.size(), P = packs(t);
  bool any_prismatic = false;
  for (int i = 0; i < n; ++i) any_prismatic = any_prismatic || !revolute(t, i);
  w.line("// Gravity torques g = rnea(q, 0, 0) and dg/dq from the composite first moments (a forward_pass first):");
  w.line("// with r_i = Yc_i.h - Yc_i.m o_i, a_i the joint axis and M_i = Yc_i.m (emit_passes.cpp has the derivation)");
  w.line("//   g_i = -a_i . (r_i x g) (revolute), -M_i a_i . g (prismatic);");
  w.line("//   dg_ij, i in the subtree of j, j revolute: -(a_j . (a_i x (r_i x g)) + (a_i . r_i)(a_j . g) - (a_i . a_j)(r_i . g))");
  w.line("//          (i prismatic: -M_i a_j . (a_i x g));  j prismatic: 0;");
  w.line("//   dg_ij, i a strict ancestor of j, i revolute: -((a_i . r_j)(a_j . g) - (a_i . a_j)(r_j . g))");
  w.line("//          (j prismatic: -M_j a_i . (a_j x g));  i prismatic: 0;  other branches: 0.");
  w.open("RBD_INLINE void gravity_terms(const LanePass& d, VectorQ& g, MatrixQ& dg_dq) noexcept");
  w.line("const lanes::Vec3 gv = {{lanes::Pack{} + " + lit(t.gravity.x()) + ", lanes::Pack{} + " + lit(t.gravity.y()) +
         ", lanes::Pack{} + " + lit(t.gravity.z()) + "}};");
  w.line("lanes::Vec3 a[kPacks], r[kPacks], axu[kPacks]" + std::string(any_prismatic ? ", axg[kPacks]" : "") + ";");
  w.line("lanes::Block<1> ar[kPacks], rg[kPacks], ag[kPacks];");
  w.line("lanes::Pack gp[kPacks];");
  for (int k = 0; k < P; ++k) emit_gravity_pack(w, t, k, any_prismatic);
  w.line("lanes::store(g.data(), gp, kNv);");
  for (int j = 0; j < n; ++j) emit_gravity_column(w, t, j);
  w.close();
  w.line();
}

// Lane i of out = lane parent(i) of in (zero for a root): a chain pack is one lane shift, its first body
// then takes its parent's value; other packs body by body.
void emit_parent_values(CodeWriter& w, const LaneTree& t, const std::string& out, const std::string& in) {
  w.line("lanes::Spatial " + out + "[kPacks] = {};");
  for (int k = 0; k < packs(t); ++k) {
    const int first = t.W * k;
    if (chain_pack(t, k)) {
      w.line(pack_of(out, k) + " = lanes::shifted_up_one(" + pack_of(in, k) + ");  // " + pack_bodies(t, k) + ": a chain");
      if (!is_root(t, first)) w.line("lanes::add_lane(" + out + ", " + idx(first) + ", " + in + ", " + parent_of(t, first) + ");");
    } else {
      for (int i = first; i < std::min(first + t.W, t.size()); ++i)
        if (!is_root(t, i)) w.line("lanes::set_copy(" + out + ", " + idx(i) + ", " + in + ", " + parent_of(t, i) + ");");
    }
  }
}

// The end-effector Jacobian and linear-velocity partials of the frame on body b, lane-wise (the formulas of
// emit_kinematics.cpp's ee_jacobian_columns and ee_velocity_terms, on the twists of forward_pass).
void emit_ee_terms(CodeWriter& w, const LaneTree& t, int b) {
  const std::string B = idx(b);
  w.line("// The end effector at pe on body " + B + " (twist vel_b): for joint j supporting body " + B + ", with jl_j = s_j.v + s_j.w x pe,");
  w.line("//   J_j = (jl_j, s_j.w),  d v_ee / dv_j = jl_j,  d v_ee / dq_j = dvb.v + dvb.w x pe + vel_b.w x jl_j,");
  w.line("//   dvb = s_j x (vel_b - vel_parent(j)); the other columns zero. v_ee = vel_b.v + vel_b.w x pe.");
  w.open("RBD_INLINE void ee_terms(const LanePass& d, const rbd::Vec3& pe, Matrix6Q& J, Eigen::Vector3d& vel, Matrix3Q& d_dq, Matrix3Q& d_dv) noexcept");
  w.line("const rbd::Motion vb = lanes::motion(d.vel, " + B + ");");
  w.line("vel = vb.v + rbd::cross3(vb.w, pe);");
  w.line("const lanes::Vec3 pv = {{lanes::Pack{} + pe[0], lanes::Pack{} + pe[1], lanes::Pack{} + pe[2]}};");
  w.line("const lanes::Vec3 wb = {{lanes::Pack{} + vb.w[0], lanes::Pack{} + vb.w[1], lanes::Pack{} + vb.w[2]}};");
  w.line("const lanes::Vec3 lb = {{lanes::Pack{} + vb.v[0], lanes::Pack{} + vb.v[1], lanes::Pack{} + vb.v[2]}};");
  emit_parent_values(w, t, "vp", "d.vel");
  w.line("lanes::Spatial Jl[kPacks];");
  w.line("lanes::Vec3 dq[kPacks], dv[kPacks];");
  for (int k = 0; k < packs(t); ++k) {
    const std::string K = idx(k);
    w.open("");
    w.line("const lanes::Spatial& s = d.s[" + K + "];");
    w.line("const lanes::Vec3 a = lanes::angular(s), jl = lanes::linear(s) + lanes::cross(a, pv);");
    w.line("const lanes::Spatial rel = {{wb.c[0] - vp[" + K + "].c[0], wb.c[1] - vp[" + K + "].c[1], wb.c[2] - vp[" + K + "].c[2], lb.c[0] - vp[" + K +
           "].c[3], lb.c[1] - vp[" + K + "].c[4], lb.c[2] - vp[" + K + "].c[5]}};");
    w.line("const lanes::Spatial dvb = lanes::cross_motion(s, rel);");
    w.line("const lanes::Vec3 dqk = lanes::linear(dvb) + lanes::cross(lanes::angular(dvb), pv) + lanes::cross(wb, jl);");
    w.line("const lanes::Mask m = " + mask_of_index(t, k, [&](int j) { return t.supports(j, b); }) + ";");
    w.open("for (int c = 0; c < 3; ++c)");
    w.line("Jl[" + K + "].c[c] = lanes::select(m, jl.c[c], lanes::Pack{});");
    w.line("Jl[" + K + "].c[3 + c] = lanes::select(m, a.c[c], lanes::Pack{});");
    w.line("dq[" + K + "].c[c] = lanes::select(m, dqk.c[c], lanes::Pack{});");
    w.line("dv[" + K + "].c[c] = Jl[" + K + "].c[c];");
    w.close();
    w.close();
  }
  w.line("lanes::store_columns(J.data(), Jl, kNv);");
  w.line("lanes::store_columns(d_dq.data(), dq, kNv);");
  w.line("lanes::store_columns(d_dv.data(), dv, kNv);");
  w.close();
  w.line();
}

}  // namespace lanes_emit

namespace passes {
void forward_dynamics_derivatives(CodeWriter& w, const std::string& ddq, const std::string& dq, const std::string& dv,
                                  const std::string& Minv, const std::function<void(CodeWriter&)>& independent, bool overlap) {
  w.line("// zero-acceleration pass: M^-1, nle; ddq = M^-1 (tau - nle); then d tau/dq, d tau/dv at (q, v, ddq)");
  w.line("detail::forward_pass(q, v, d);");
  w.line("rbd::lanes::Pack Mi[kNv][detail::kPacks], nle[detail::kPacks], ddqq[detail::kPacks];");
  w.line("detail::inverse_inertia(d, Mi);");
  w.line("detail::bias_torques(d, nle);");
  w.line("rbd::lanes::Pack dtau_dq[kNv][detail::kPacks], dtau_dv[kNv][detail::kPacks];");
  if (overlap) {
    w.line("// what needs no joint accelerations next, so that it runs during the factorisation's chain of divisions");
    w.line("detail::velocity_partials(d, false, dtau_dv);");
    if (independent) independent(w);
  }
  w.line("rbd::lanes::solved(Mi, tau.data(), nle, ddqq);");
  w.line("rbd::lanes::store(" + ddq + ".data(), ddqq, kNv);");
  w.line("for (int c = 0; c < kNv; ++c) rbd::lanes::store(&" + Minv + "(0, c), Mi[c], kNv);");
  w.line("detail::add_joint_accelerations(d, ddqq);");
  if (!overlap) w.line("detail::velocity_partials(d, false, dtau_dv);");
  w.line("detail::position_partials(d, dtau_dq);");
  w.line("// d ddq/dq = -M^-1 d tau/dq, d ddq/dv = -M^-1 d tau/dv");
  w.line("rbd::lanes::negated_products(Mi, dtau_dq, dtau_dv, " + dq + ".data(), " + dv + ".data());");
  if (!overlap && independent) independent(w);
}
}  // namespace passes

std::string emit_lane_passes(const EmitContext& ctx) {
  using namespace lanes_emit;
  const LaneTree t{ctx.tree, ctx.lane_width};
  CodeWriter w;
  w.line(banner(ctx, "Passes of the dynamics derivatives in body lanes (structure of arrays, rbd/lanes.hpp), robot '" + ctx.tree.robot_name + "'."));
  w.line("#pragma once");
  w.line();
  w.line("#include \"model_detail.hpp\"");
  w.line("#include \"rbd/lanes.hpp\"");
  w.line();
  w.open("namespace " + ctx.ns + "::detail");
  w.line();
  w.line("namespace lanes = rbd::lanes;");
  w.line();
  emit_constants(w, t);
  w.line("// The base acceleration -g (RBDA 5.3), as the value of one lane.");
  w.line("inline constexpr lanes::Row<6> kBaseAcceleration = {{0.0, 0.0, 0.0, " + lit(-t.gravity.x()) + ", " + lit(-t.gravity.y()) +
         ", " + lit(-t.gravity.z()) + "}};");
  w.line();
  emit_struct(w);
  emit_placements(w, t);
  emit_forward(w, t, false);
  emit_forward(w, t, true);
  emit_mass_matrix(w, t);
  emit_inverse_inertia(w, t);
  emit_joint_accelerations(w, t);
  emit_torque_partials(w, t);
  emit_gravity(w, t);
  const int ee_body = ctx.tree.frames[static_cast<size_t>(ctx.tree.ee_frame)].body;
  if (ee_body >= 0) emit_ee_terms(w, t, ee_body);
  w.close("}  // namespace " + ctx.ns + "::detail");
  return w.str();
}

}  // namespace codegen
