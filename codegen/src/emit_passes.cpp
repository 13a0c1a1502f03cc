// Passes shared by several algorithm files.
#include <algorithm>

#include "emitters.hpp"

namespace codegen::passes {

void begin_algorithm_file(CodeWriter& w, const EmitContext& ctx, const std::string& what, const std::string& include) {
  w.line(banner(ctx, what));
  w.line("#include \"" + include + "\"");
  w.line();
  w.open("namespace " + ctx.ns);
  w.line();
}

void end_algorithm_file(CodeWriter& w, const EmitContext& ctx) { w.close("}  // namespace " + ctx.ns); }

std::string routine_file(const EmitContext& ctx, const std::string& what, const std::string& include,
                         const std::string& signature, const std::function<void(CodeWriter&)>& body) {
  CodeWriter w;
  begin_algorithm_file(w, ctx, what, include);
  w.open(signature);
  body(w);
  w.close();
  end_algorithm_file(w, ctx);
  return w.str();
}

void composite_inertias(CodeWriter& w) {
  w.line("detail::LanePass d;");
  w.line("detail::composite_inertias(q, d);");
}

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

// Generalized gravity of a tree from first moments. With g the gravity acceleration (world), joint i's
// axis a_i through o_i (the body-frame origin, on the axis) and M_i the subtree mass:
//   r_i = sum_{k in S_i} m_k (c_k - o_i) = C_i - M_i o_i,   C_i = sum_{k in S_i} (m_k p_k + R_k h_k)
//   revolute:  g_i = -a_i . (r_i x g)          prismatic: g_i = -M_i a_i . g
// Derivatives (a revolute joint j turns its subtree S_j about (a_j, o_j): a point p moves by
// a_j x (p - o_j), a direction d by a_j x d; a prismatic joint translates S_j by a_j):
//   j ancestor of i or j = i, j revolute: da_i = a_j x a_i, dr_i = a_j x r_i, so with
//     (b x r) x g = r (b.g) - b (r.g):   dg_i/dq_j = -[a_j . (a_i x (r_i x g)) + (a_i.r_i)(a_j.g) - (a_i.a_j)(r_i.g)]
//     (i prismatic: -M_i a_j . (a_i x g));  j prismatic: 0 (translation changes neither axes nor r_i)
//   j descendant of i: only S_j moves, dr_i = a_j x r_j (revolute) or M_j a_j (prismatic):
//     dg_i/dq_j = -[(a_i.r_j)(a_j.g) - (a_i.a_j)(r_j.g)]   or   -M_j a_i . (a_j x g);  i prismatic: 0
//   otherwise (other branch): 0.
void gravity_moments(CodeWriter& w, const KinematicTree& t, bool derivatives) {
  const int n = t.size();
  const Eigen::Vector3d& gv = t.gravity;
  w.line("detail::Kinematics k;");
  w.line("detail::poses(q, k);");
  w.line("const rbd::Vec3 gv(" + lit(gv.x()) + ", " + lit(gv.y()) + ", " + lit(gv.z()) + ");");
  w.line("rbd::Vec3 C[kNumBodies];");
  std::vector<double> msub(static_cast<size_t>(n), 0.0);
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = t.bodies[static_cast<size_t>(i)];
    msub[static_cast<size_t>(i)] += b.mass;
    if (b.parent >= 0) msub[static_cast<size_t>(b.parent)] += msub[static_cast<size_t>(i)];
  }
  for (int i = 0; i < n; ++i) {
    const Body& b = t.bodies[static_cast<size_t>(i)];
    const std::string I = idx(i);
    std::string e;
    if (b.mass != 0.0) e = lit(b.mass) + " * k.p[" + I + "]";
    if (!b.h.isZero())
      e += std::string(e.empty() ? "" : " + ") + "k.R[" + I + "] * rbd::Vec3(" + lit(b.h.x()) + ", " + lit(b.h.y()) +
           ", " + lit(b.h.z()) + ")";
    w.line("C[" + I + "] = " + (e.empty() ? std::string("rbd::Vec3::Zero()") : e) + ";");
  }
  composite_sums(w, t, {"C"});
  w.line("rbd::Vec3 a[kNumBodies], r[kNumBodies];");
  for (int i = 0; i < n; ++i) {
    const std::string I = idx(i);
    w.line("a[" + I + "] = k.R[" + I + "].col(2);");
    w.line("r[" + I + "] = C[" + I + "] - " + lit(msub[static_cast<size_t>(i)]) + " * k.p[" + I + "];");
  }
  if (derivatives) w.line("double ag[kNumBodies], ar[kNumBodies], rg[kNumBodies];");
  bool any_prismatic = false;
  for (const Body& b : t.bodies) any_prismatic = any_prismatic || b.type == JointType::Prismatic;
  if (derivatives) w.line(any_prismatic ? "rbd::Vec3 axu[kNumBodies], axg[kNumBodies];" : "rbd::Vec3 axu[kNumBodies];");
  for (int i = 0; i < n; ++i) {
    const std::string I = idx(i);
    const bool rev = t.bodies[static_cast<size_t>(i)].type == JointType::Revolute;
    if (rev) {
      w.open("");
      w.line("const rbd::Vec3 u = rbd::cross3(r[" + I + "], gv);");
      w.line("g[" + I + "] = -rbd::dot3(a[" + I + "], u);");
      if (derivatives) {
        w.line("axu[" + I + "] = rbd::cross3(a[" + I + "], u);");
        w.line("ar[" + I + "] = rbd::dot3(a[" + I + "], r[" + I + "]);");
        w.line("rg[" + I + "] = rbd::dot3(r[" + I + "], gv);");
      }
      w.close();
    } else {
      w.line("g[" + I + "] = " + lit(-msub[static_cast<size_t>(i)]) + " * rbd::dot3(a[" + I + "], gv);");
    }
    if (derivatives) {
      w.line("ag[" + I + "] = rbd::dot3(a[" + I + "], gv);");
      if (!rev) w.line("axg[" + I + "] = rbd::cross3(a[" + I + "], gv);");
    }
  }
}

void gravity_jacobian(CodeWriter& w, const KinematicTree& t, const std::string& out) {
  const int n = t.size();
  std::vector<double> msub(static_cast<size_t>(n), 0.0);
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = t.bodies[static_cast<size_t>(i)];
    msub[static_cast<size_t>(i)] += b.mass;
    if (b.parent >= 0) msub[static_cast<size_t>(b.parent)] += msub[static_cast<size_t>(i)];
  }
  auto ancestor_or_self = [&](int j, int i) {  // j on the path from i to the root
    for (int k = i; k >= 0; k = t.bodies[static_cast<size_t>(k)].parent)
      if (k == j) return true;
    return false;
  };
  for (int i = 0; i < n; ++i) {
    const bool rev_i = t.bodies[static_cast<size_t>(i)].type == JointType::Revolute;
    const std::string I = idx(i);
    for (int j = 0; j < n; ++j) {
      const bool rev_j = t.bodies[static_cast<size_t>(j)].type == JointType::Revolute;
      const std::string J = idx(j);
      const std::string lhs = out + "(" + I + ", " + J + ") = ";
      if (ancestor_or_self(j, i)) {
        if (!rev_j) {
          w.line(lhs + "0.0;");
        } else if (rev_i) {
          w.line(lhs + "-(rbd::dot3(a[" + J + "], axu[" + I + "]) + ar[" + I + "] * ag[" + J + "] - rbd::dot3(a[" + I +
                 "], a[" + J + "]) * rg[" + I + "]);");
        } else {
          w.line(lhs + lit(-msub[static_cast<size_t>(i)]) + " * rbd::dot3(a[" + J + "], axg[" + I + "]);");
        }
      } else if (ancestor_or_self(i, j)) {  // j strict descendant of i
        if (!rev_i) {
          w.line(lhs + "0.0;");
        } else if (rev_j) {
          w.line(lhs + "-(rbd::dot3(a[" + I + "], r[" + J + "]) * ag[" + J + "] - rbd::dot3(a[" + I + "], a[" + J +
                 "]) * rg[" + J + "]);");
        } else {
          w.line(lhs + lit(-msub[static_cast<size_t>(j)]) + " * rbd::dot3(a[" + I + "], axg[" + J + "]);");
        }
      } else {
        w.line(lhs + "0.0;");
      }
    }
  }
}

void world_inertias(CodeWriter& w) {
  w.line("rbd::Inertia Y[kNumBodies];");
  w.line("detail::world_inertias(k, Y);");
}

}  // namespace codegen::passes
