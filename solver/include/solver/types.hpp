// Sizes, fixed-size Eigen types and the status enum shared by the whole solver.
//
// The solver is generic over the robot's joint count N (namespace solver::generic: every class and
// function that depends on it is a template on N, explicitly instantiated in the library's .cpp files
// for the counts SOLVER_JOINT_COUNTS lists). The state is x = (q, v) in R^2N and the control u = tau in
// R^N (full actuation). Public interfaces use the natural 2N-vector layout. Internally the Riccati
// recursion works in a padded 16 layout (q at rows 0..N-1, zero rows N..7, v at rows 8..8+N-1, zero rows
// up to 15) so that the q- and v-blocks are 8-row, 32-byte-aligned blocks that vectorise with AVX2; the
// padding rows and columns are kept exactly zero. The layout holds N <= 8 joints.
//
// The names without a template argument (solver::kNq, VectorQ, RobotModel, FddpSolver, ...) are the
// 7-joint instantiation, the KUKA iiwa's (and the Panda's) size, which the rest of the tree uses.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <tuple>
#include <utility>

namespace solver {

inline constexpr int kNp = 16;   // padded state dimension (internal)
inline constexpr int kVOff = 8;  // offset of v in the padded layout

// Horizon capacity: the solver's buffers are sized for N <= kMaxHorizon running nodes.
inline constexpr int kMaxHorizon = 128;

// The joint counts the solver library is compiled for: X(n) for each (the explicit instantiations of
// its .cpp files). A robot of another joint count has no solver (is_solver_joint_count says so).
#define SOLVER_JOINT_COUNTS(X) X(6) X(7)
#define SOLVER_JOINT_COUNT_ITEM(n) n,
inline constexpr std::array kSolverJointCounts{SOLVER_JOINT_COUNTS(SOLVER_JOINT_COUNT_ITEM)};
#undef SOLVER_JOINT_COUNT_ITEM
template <int N>
inline constexpr bool is_solver_joint_count = std::ranges::find(kSolverJointCounts, N) != kSolverJointCounts.end();

namespace detail {
template <template <int> class T, std::size_t... I>
std::tuple<T<kSolverJointCounts[I]>...> per_joint_count(std::index_sequence<I...>);
}  // namespace detail
// std::tuple<T<n>...> over the solver's joint counts (one member per count, std::get<T<n>> picks it).
template <template <int> class T>
using PerJointCount = decltype(detail::per_joint_count<T>(std::make_index_sequence<kSolverJointCounts.size()>{}));

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
// Padded internal types (every joint count).
using VectorP = Eigen::Matrix<double, kNp, 1>;
using MatrixP = Eigen::Matrix<double, kNp, kNp>;

// Every way solve() / init() / a setter can end. Nothing in the solver throws.
enum class Status : std::uint8_t {
  Ok,                   // init() / a setter succeeded
  Converged,            // the stopping test passed after a step from a feasible trajectory
  MaxIterations,        // iteration limit reached (the trajectory is the last accepted one)
  Timeout,              // the wall-clock budget ran out (time_limit_s between iterations, or the deadline cut the work)
  NonFinite,            // NaN/Inf in an evaluation (warm start, derivatives or every line-search trial)
  LineSearchFailed,     // steps kept being too short until the regularisation hit its maximum
  RegularisationLimit,  // the backward pass kept failing (Quu not positive definite) up to reg_max
  InvalidInput,         // bad problem / options / warm start / setter argument; nothing was changed
  NotInitialised,       // solve() before a successful init()
};

const char* to_string(Status s) noexcept;

namespace generic {

// Sizes of an N-joint robot.
template <int N>
inline constexpr int kNq = N;
template <int N>
inline constexpr int kNv = N;
template <int N>
inline constexpr int kNx = 2 * N;
template <int N>
inline constexpr int kNu = N;

template <int N>
using VectorQ = Eigen::Matrix<double, N, 1>;
template <int N>
using VectorU = Eigen::Matrix<double, N, 1>;
template <int N>
using VectorX = Eigen::Matrix<double, 2 * N, 1>;
template <int N>
using MatrixQ = Eigen::Matrix<double, N, N>;
template <int N>
using MatrixU = Eigen::Matrix<double, N, N>;
template <int N>
using Matrix3Q = Eigen::Matrix<double, 3, N>;
template <int N>
using Matrix6Q = Eigen::Matrix<double, 6, N>;
template <int N>
using MatrixX = Eigen::Matrix<double, 2 * N, 2 * N>;
template <int N>
using MatrixXU = Eigen::Matrix<double, 2 * N, N>;
template <int N>
using MatrixUX = Eigen::Matrix<double, N, 2 * N>;
template <int N>
using MatrixPU = Eigen::Matrix<double, kNp, N>;
template <int N>
using MatrixUP = Eigen::Matrix<double, N, kNp>;

// Zeroes the rows first..7 of an 8-row (q-block) matrix, or the padding rows (first..7 and
// 8+first..15) of a padded 16-row matrix or vector: one row at a time (one store per entry).
template <int first, class Padded>
inline void zero_padding_rows(Padded& m) noexcept {
  static_assert(first >= 1 && first <= kVOff, "the padded layout holds at most 8 joints");
  static_assert(Padded::RowsAtCompileTime == kVOff || Padded::RowsAtCompileTime == kNp);
  for (int r = first; r < kVOff; ++r) m.row(r).setZero();
  if constexpr (Padded::RowsAtCompileTime == kNp)
    for (int r = kVOff + first; r < kNp; ++r) m.row(r).setZero();
}

// Packing between the public 2N-layout and the internal padded 16-layout.
template <int N>
inline void pad(const VectorX<N>& x, VectorP& xp) noexcept {
  xp.template head<N>() = x.template head<N>();
  for (int i = N; i < kVOff; ++i) xp(i) = 0.0;
  xp.template segment<N>(kVOff) = x.template tail<N>();
  for (int i = kVOff + N; i < kNp; ++i) xp(i) = 0.0;
}
template <int N>
inline void unpad(const VectorP& xp, VectorX<N>& x) noexcept {
  x.template head<N>() = xp.template head<N>();
  x.template tail<N>() = xp.template segment<N>(kVOff);
}

}  // namespace generic

// The 7-joint names (the iiwa's size).
inline constexpr int kNq = generic::kNq<7>;
inline constexpr int kNv = generic::kNv<7>;
inline constexpr int kNx = generic::kNx<7>;  // 14
inline constexpr int kNu = generic::kNu<7>;
using VectorQ = generic::VectorQ<7>;
using VectorU = generic::VectorU<7>;
using VectorX = generic::VectorX<7>;
using MatrixQ = generic::MatrixQ<7>;
using MatrixU = generic::MatrixU<7>;
using Matrix3Q = generic::Matrix3Q<7>;
using Matrix6Q = generic::Matrix6Q<7>;
using MatrixX = generic::MatrixX<7>;
using MatrixXU = generic::MatrixXU<7>;
using MatrixUX = generic::MatrixUX<7>;
using MatrixPU = generic::MatrixPU<7>;
using MatrixUP = generic::MatrixUP<7>;

}  // namespace solver
