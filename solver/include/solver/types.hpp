// Sizes, fixed-size Eigen types and the status enum shared by the whole solver.
//
// The state is x = (q, v) in R^14 and the control u = tau in R^7 (full actuation). Public interfaces use
// the natural 14-vector layout. Internally the Riccati recursion works in a padded 16 layout
// (q at rows 0..6, a zero row 7, v at rows 8..14, a zero row 15) so that the q- and v-blocks are 8-row,
// 32-byte-aligned blocks that vectorise with AVX2; the padding rows and columns are kept exactly zero.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace solver {

inline constexpr int kNq = 7;
inline constexpr int kNv = 7;
inline constexpr int kNx = kNq + kNv;  // 14
inline constexpr int kNu = 7;
inline constexpr int kNp = 16;         // padded state dimension (internal)
inline constexpr int kVOff = 8;        // offset of v in the padded layout

// Horizon capacity: the solver's buffers are sized for N <= kMaxHorizon running nodes.
inline constexpr int kMaxHorizon = 128;

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using VectorQ = Eigen::Matrix<double, kNq, 1>;
using VectorU = Eigen::Matrix<double, kNu, 1>;
using VectorX = Eigen::Matrix<double, kNx, 1>;
using MatrixQ = Eigen::Matrix<double, kNq, kNq>;
using MatrixU = Eigen::Matrix<double, kNu, kNu>;
using Matrix3Q = Eigen::Matrix<double, 3, kNq>;
using Matrix6Q = Eigen::Matrix<double, 6, kNq>;
using MatrixX = Eigen::Matrix<double, kNx, kNx>;
using MatrixXU = Eigen::Matrix<double, kNx, kNu>;
using MatrixUX = Eigen::Matrix<double, kNu, kNx>;

// Padded internal types.
using VectorP = Eigen::Matrix<double, kNp, 1>;
using MatrixP = Eigen::Matrix<double, kNp, kNp>;
using MatrixPU = Eigen::Matrix<double, kNp, kNu>;
using MatrixUP = Eigen::Matrix<double, kNu, kNp>;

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

// Packing between the public 14-layout and the internal padded 16-layout.
inline void pad(const VectorX& x, VectorP& xp) noexcept {
  xp.head<kNq>() = x.head<kNq>();
  xp(kNq) = 0.0;
  xp.segment<kNv>(kVOff) = x.tail<kNv>();
  xp(kNp - 1) = 0.0;
}
inline void unpad(const VectorP& xp, VectorX& x) noexcept {
  x.head<kNq>() = xp.head<kNq>();
  x.tail<kNv>() = xp.segment<kNv>(kVOff);
}

}  // namespace solver
