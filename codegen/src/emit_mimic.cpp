// A robot with mimic joints that follow a moving joint. Its coordinates are the independent joints; the
// full tree keeps one body per moving joint (mimic bodies included) and its code is generated as for any
// robot, in <ns>::full. With G = d q_full / d q (one entry per row: 1 for an independent joint, the
// multiplier for a mimic, in its master's column), q_full = G q + offset, v_full = G v, a_full = G a, and
// the reduced system's dynamics are (as Pinocchio's models with mimic joints):
//   tau = G^T tau_full(q_full, v_full, a_full),   M = G^T M_full G,   nle = G^T nle_full,   g = G^T g_full,
//   d tau/dq = G^T (d tau_full/d q_full) G (likewise d/dv; q_full is affine in q),
//   ddq = M^-1 (tau - nle),   d ddq/dq = -M^-1 d tau/dq (q, v, ddq),   d ddq/dv = -M^-1 d tau/dv,
//   J = J_full G.
// A mimic can couple two branches (the Panda's fingers) or bodies that are not adjacent, where M has no
// tree-sparse factorisation: M is factorised dense (Cholesky, fixed size).
#include <sstream>

#include "emitters.hpp"
#include "error.hpp"

namespace codegen {
namespace {

// One line per line of `text`, at the writer's indentation.
void lines(CodeWriter& w, const std::string& text) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) w.line(l);
}

template <class F>
std::string per_body(const KinematicTree& t, F f) {
  std::string s;
  for (int i = 0; i < t.size(); ++i) s += (i ? ", " : "") + f(t.bodies[static_cast<size_t>(i)], i);
  return s;
}

const char* const kMaps = R"(// q_full = G q + offset.
inline full::VectorQ full_position(const VectorQ& q) noexcept {
  full::VectorQ x;
  for (int i = 0; i < full::kNv; ++i) x[i] = kScale[i] * q[kCoordinate[i]] + kOffset[i];
  return x;
}
// v_full = G v (and a, ddq alike).
inline full::VectorQ full_rate(const VectorQ& v) noexcept {
  full::VectorQ x;
  for (int i = 0; i < full::kNv; ++i) x[i] = kScale[i] * v[kCoordinate[i]];
  return x;
}
// A G: each column of A added, scaled, to its coordinate's.
template <int Rows>
inline Eigen::Matrix<double, Rows, kNv> times_g(const Eigen::Matrix<double, Rows, full::kNv>& A) noexcept {
  Eigen::Matrix<double, Rows, kNv> out = Eigen::Matrix<double, Rows, kNv>::Zero();
  for (int i = 0; i < full::kNv; ++i) out.col(kCoordinate[i]) += kScale[i] * A.col(i);
  return out;
}
// G^T x.
inline VectorQ project(const full::VectorQ& x) noexcept {
  VectorQ out = VectorQ::Zero();
  for (int i = 0; i < full::kNv; ++i) out[kCoordinate[i]] += kScale[i] * x[i];
  return out;
}
// G^T A G.
inline MatrixQ project(const full::MatrixQ& A) noexcept {
  const Eigen::Matrix<double, full::kNv, kNv> AG = times_g<full::kNv>(A);
  MatrixQ out = MatrixQ::Zero();
  for (int i = 0; i < full::kNv; ++i) out.row(kCoordinate[i]) += kScale[i] * AG.row(i);
  return out;
}
// G^T M G for a symmetric M, exactly symmetric (the upper triangle mirrored).
inline MatrixQ project_symmetric(const full::MatrixQ& M) noexcept {
  const MatrixQ P = project(M);
  return P.selfadjointView<Eigen::Upper>();
}
// M^-1 from M's Cholesky factorisation, exactly symmetric.
inline void inverse(const Eigen::LLT<MatrixQ>& llt, MatrixQ& Minv) noexcept {
  const MatrixQ X = llt.solve(MatrixQ::Identity());
  Minv = 0.5 * (X + X.transpose());
}
inline Placement placement(const full::Placement& p) noexcept { return {p.rotation, p.translation}; }
)";

const char* const kKinematics = R"(void ee_placement(const VectorQ& q, Placement& oMee) noexcept {
  full::Placement p;
  full::ee_placement(detail::full_position(q), p);
  oMee = detail::placement(p);
}

void link_placements(const VectorQ& q, std::array<Placement, kNumFrames>& oMf) noexcept {
  std::array<full::Placement, kNumFrames> p;
  full::link_placements(detail::full_position(q), p);
  for (int f = 0; f < kNumFrames; ++f) oMf[f] = detail::placement(p[f]);
}

void ee_jacobian(const VectorQ& q, Placement& oMee, Matrix6Q& J) noexcept {
  full::Placement p;
  full::Matrix6Q J_full;
  full::ee_jacobian(detail::full_position(q), p, J_full);
  oMee = detail::placement(p);
  J = detail::times_g<6>(J_full);
}

void ee_velocity_derivatives(const VectorQ& q, const VectorQ& v, Eigen::Vector3d& ee_linear_velocity, Matrix3Q& d_dq,
                             Matrix3Q& d_dv) noexcept {
  full::Matrix3Q dq, dv;
  full::ee_velocity_derivatives(detail::full_position(q), detail::full_rate(v), ee_linear_velocity, dq, dv);
  d_dq = detail::times_g<3>(dq);
  d_dv = detail::times_g<3>(dv);
}
)";

const char* const kRnea = R"(void rnea(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorQ& tau) noexcept {
  full::VectorQ t;
  full::rnea(detail::full_position(q), detail::full_rate(v), detail::full_rate(a), t);
  tau = detail::project(t);
}

void nle(const VectorQ& q, const VectorQ& v, VectorQ& out) noexcept {
  full::VectorQ t;
  full::nle(detail::full_position(q), detail::full_rate(v), t);
  out = detail::project(t);
}

void gravity(const VectorQ& q, VectorQ& g) noexcept {
  full::VectorQ t;
  full::gravity(detail::full_position(q), t);
  g = detail::project(t);
}
)";

const char* const kCrba = R"(void crba(const VectorQ& q, MatrixQ& M) noexcept {
  full::MatrixQ M_full;
  full::crba(detail::full_position(q), M_full);
  M = detail::project_symmetric(M_full);
}
)";

const char* const kMinv = R"(void minv(const VectorQ& q, MatrixQ& Minv) noexcept {
  MatrixQ M;
  crba(q, M);
  detail::inverse(Eigen::LLT<MatrixQ>(M), Minv);
}
)";

const char* const kAba = R"(void aba(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq) noexcept {
  VectorQ bias;
  nle(q, v, bias);
  MatrixQ M;
  crba(q, M);
  const Eigen::LLT<MatrixQ> llt(M);
  ddq = llt.solve(tau - bias);
}
)";

const char* const kRneaDerivatives = R"(void rnea_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& a, MatrixQ& dtau_dq,
                      MatrixQ& dtau_dv) noexcept {
  full::MatrixQ dq, dv;
  full::rnea_derivatives(detail::full_position(q), detail::full_rate(v), detail::full_rate(a), dq, dv);
  dtau_dq = detail::project(dq);
  dtau_dv = detail::project(dv);
}

void gravity_derivatives(const VectorQ& q, VectorQ& g, MatrixQ& dg_dq) noexcept {
  full::VectorQ g_full;
  full::MatrixQ dg_full;
  full::gravity_derivatives(detail::full_position(q), g_full, dg_full);
  g = detail::project(g_full);
  dg_dq = detail::project(dg_full);
}
)";

const char* const kAbaDerivatives = R"(void aba_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& tau, VectorQ& ddq, MatrixQ& dddq_dq,
                     MatrixQ& dddq_dv, MatrixQ& Minv) noexcept {
  const full::VectorQ q_full = detail::full_position(q), v_full = detail::full_rate(v);
  full::MatrixQ M_full;
  full::crba(q_full, M_full);
  full::VectorQ bias;
  full::nle(q_full, v_full, bias);
  const Eigen::LLT<MatrixQ> llt(detail::project_symmetric(M_full));
  ddq = llt.solve(tau - detail::project(bias));
  detail::inverse(llt, Minv);
  full::MatrixQ dq, dv;
  full::rnea_derivatives(q_full, v_full, detail::full_rate(ddq), dq, dv);
  dddq_dq.noalias() = -Minv * detail::project(dq);
  dddq_dv.noalias() = -Minv * detail::project(dv);
}
)";

const char* const kNode = R"(void node_derivatives(const VectorQ& q, const VectorQ& v, const VectorQ& tau, const NodeOutputs& out) noexcept {
  aba_derivatives(q, v, tau, out.ddq, out.dddq_dq, out.dddq_dv, out.Minv);
  gravity_derivatives(q, out.g, out.dg_dq);
  ee_jacobian(q, out.ee, out.ee_jacobian);
  ee_velocity_derivatives(q, v, out.ee_linear_velocity, out.ee_dvel_dq, out.ee_dvel_dv);
}
)";

}  // namespace

std::string emit_mimic_detail(const EmitContext& ctx) {
  const KinematicTree& t = ctx.tree;
  CodeWriter w;
  w.line();
  w.line("#include <Eigen/Cholesky>");
  w.line();
  w.line("// The coordinates (namespace " + ctx.ns + ") and the full tree (" + ctx.ns + "::full): body i of the full tree");
  w.line("// moves with q_full[i] = kScale[i] q[kCoordinate[i]] + kOffset[i] (1 and 0 for an independent joint, the");
  w.line("// <mimic>'s multiplier and offset for a mimic); G = d q_full / d q has the entry kScale[i] in row i.");
  w.open("namespace " + ctx.ns + "::detail");
  w.line();
  w.line("inline constexpr std::array<int, full::kNv> kCoordinate = {" +
         per_body(t, [&](const Body&, int i) { return idx(t.coordinate(i)); }) + "};");
  w.line("inline constexpr std::array<double, full::kNv> kScale = {" +
         per_body(t, [](const Body& b, int) { return lit(b.mimic_master >= 0 ? b.mimic_multiplier : 1.0); }) + "};");
  w.line("inline constexpr std::array<double, full::kNv> kOffset = {" +
         per_body(t, [](const Body& b, int) { return lit(b.mimic_master >= 0 ? b.mimic_offset : 0.0); }) + "};");
  w.line();
  lines(w, kMaps);
  w.line();
  w.close("}  // namespace " + ctx.ns + "::detail");
  return w.str();
}

std::string emit_mimic_routines(const EmitContext& ctx, const std::string& file) {
  const std::pair<const char*, const char*> table[] = {
      {"kinematics.cpp", kKinematics}, {"rnea.cpp", kRnea}, {"crba.cpp", kCrba},
      {"minv.cpp", kMinv}, {"aba.cpp", kAba}, {"rnea_derivatives.cpp", kRneaDerivatives},
      {"aba_derivatives.cpp", kAbaDerivatives}, {"node_derivatives.cpp", kNode}};
  CodeWriter w;
  for (const auto& [name, text] : table) {
    if (file != name) continue;
    w.line();
    w.line("// The routines of the coordinates: the full tree's above, mapped through the mimic relation (G) and");
    w.line("// projected (emit_mimic.cpp in the generator).");
    w.open("namespace " + ctx.ns);
    w.line();
    lines(w, text);
    w.close("}  // namespace " + ctx.ns);
    return w.str();
  }
  throw Error("internal: no mimic routines for " + file);
}

}  // namespace codegen
