// One emitter per generated file. Each returns the file's full text; nothing is written
// until every emitter has succeeded (main.cpp), so a failure leaves no partial output.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "code_writer.hpp"
#include "kinematic_tree.hpp"

namespace codegen {

struct EmitContext {
  const KinematicTree& tree;
  std::string ns;          // C++ namespace
  std::string provenance;  // "from <urdf> and <config>" for the file banners
  int lane_width = 4;      // doubles per SIMD pack of the lane passes (rbd::lanes::kWidth of the target ISA)
};

struct GeneratedFile {
  std::string path;  // relative to the output folder
  std::string content;
};

std::string banner(const EmitContext& ctx, const std::string& what);
// The robot's folder under include/: the namespace up to its first "::" (a robot with mimic joints has
// its full-coordinate code in <ns>::full).
inline std::string robot_dir(const EmitContext& ctx) { return ctx.ns.substr(0, ctx.ns.find("::")); }

std::string emit_header(const EmitContext& ctx);            // include/<ns>/dynamics.hpp
std::string emit_detail(const EmitContext& ctx);            // src/model_detail.hpp
std::string emit_kinematics(const EmitContext& ctx);        // src/kinematics.cpp
std::string emit_rnea(const EmitContext& ctx);              // src/rnea.cpp
std::string emit_crba(const EmitContext& ctx);              // src/crba.cpp
std::string emit_aba(const EmitContext& ctx);               // src/aba.cpp
std::string emit_minv(const EmitContext& ctx);              // src/minv.cpp
std::string emit_rnea_derivatives(const EmitContext& ctx);  // src/rnea_derivatives.cpp
std::string emit_aba_derivatives(const EmitContext& ctx);   // src/aba_derivatives.cpp
std::string emit_lane_passes(const EmitContext& ctx);       // src/lane_passes.hpp
std::string emit_node(const EmitContext& ctx);              // src/node_derivatives.cpp

// A robot with mimic joints (emit_mimic.cpp): the maps between its coordinates and the full tree's
// (appended to model_detail.hpp), and the reduced routines of one algorithm file (appended to that
// file, whose own code is the full tree's in <ns>::full): `file` is e.g. "rnea.cpp".
std::string emit_mimic_detail(const EmitContext& ctx);
std::string emit_mimic_routines(const EmitContext& ctx, const std::string& file);

std::vector<GeneratedFile> emit_all(const EmitContext& ctx);

// Shared passes, written into the algorithm files (emit_passes.cpp).
namespace passes {
// The banner, #include of the internal header and the opening of the namespace of an algorithm file.
void begin_algorithm_file(CodeWriter& w, const EmitContext& ctx, const std::string& what,
                          const std::string& include = "model_detail.hpp");
void end_algorithm_file(CodeWriter& w, const EmitContext& ctx);
// A whole algorithm file of one routine: begin_algorithm_file, `signature` with the body that `body`
// writes, end_algorithm_file.
std::string routine_file(const EmitContext& ctx, const std::string& what, const std::string& include,
                         const std::string& signature, const std::function<void(CodeWriter&)>& body);
// Inside a function with q: `detail::LanePass d` with the composite inertias (lane_passes.hpp).
void composite_inertias(CodeWriter& w);
// vel[i] = vel[parent] + s[i] v[i] for the bodies in `only` (all if empty).
void velocities(CodeWriter& w, const KinematicTree& t, const std::vector<int>& only = {});
// Composite sums over subtrees, leaves first: for each name in `arrays`, x[parent] += x[i].
void composite_sums(CodeWriter& w, const KinematicTree& t, const std::vector<std::string>& arrays);
// Y[i] = world inertia of body i.
void world_inertias(CodeWriter& w);
// Gravity from first moments (no inertia tensors): poses, then a[i] (joint axis, world), the subtree
// first moments r[i] = sum_{k in subtree(i)} m_k (c_k - o_i), and the generalized gravity g (gravity
// torques as RNEA(q, 0, 0) gives them). With `derivatives`, also the per-joint terms dg_dq needs.
void gravity_moments(CodeWriter& w, const KinematicTree& t, bool derivatives);
// dg_dq(i, j) from the terms of gravity_moments(w, t, true) (formulas in emit_passes.cpp).
void gravity_jacobian(CodeWriter& w, const KinematicTree& t, const std::string& out);
// End-effector kinematics (emit_kinematics.cpp), inside a function with `k` (poses and joint axes):
// the placement of the EE frame into `out`; with `pe` (its position) the Jacobian columns into J; with
// the body twists `rbd::Motion vel[]` (at least of ee_chain()), the EE linear velocity and its partials.
void ee_frame(CodeWriter& w, const KinematicTree& t, const std::string& out);
void ee_jacobian_columns(CodeWriter& w, const KinematicTree& t, const std::string& J);
std::vector<int> ee_chain(const KinematicTree& t);  // the bodies that support the EE frame
void ee_velocity_terms(CodeWriter& w, const KinematicTree& t, const std::string& vel, const std::string& d_dq,
                       const std::string& d_dv);
// RNEA in body coordinates (emit_local_frame.cpp): inside a function with q, v (and a when with_a),
// writes tau (or nle) into out.
void local_frame_rnea(CodeWriter& w, const KinematicTree& t, bool with_a, const std::string& out);
// Inside a function with q, v, tau and `detail::LanePass d`: ddq, its partials and M^-1 into the named
// outputs (emit_lane_passes.cpp). `independent` (may be empty) emits work that reads d after the forward
// pass but needs no joint accelerations. With `overlap` it and d tau/dv come right after the factorisation
// of M, so that they run during its chain of divisions (faster in the node routine at both lane widths,
// and in aba_derivatives with 8-lane packs, where one pack holds the iiwa: bench/README.md), else after
// the partials.
void forward_dynamics_derivatives(CodeWriter& w, const std::string& ddq, const std::string& dq, const std::string& dv,
                                  const std::string& Minv, const std::function<void(CodeWriter&)>& independent, bool overlap);
}  // namespace passes

}  // namespace codegen
