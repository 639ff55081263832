#pragma once
/// \file
/// Factorisation of the small symmetric positive definite systems of the
/// fit (the 6x6 quadric start, the damped Levenberg-Marquardt step, the
/// parameter covariance) as A = L D L^T, L unit lower triangular.
///
/// Plain loops: Eigen's LLT costs several times more at these sizes. The
/// square-root-free form keeps one reciprocal per pivot and nothing else on
/// the serial dependency chain that runs through the columns; at 6x6 the
/// square roots and the divisions of a plain Cholesky solve were most of
/// its time. Without pivoting, which positive definite matrices do not need.

#include <cmath>

#include <Eigen/Core>

/// Unrolls the loop that follows completely. The bounds are compile-time
/// constants but GCC at -O2/-O3 keeps the triangular loops of a 6x6 system
/// rolled, which leaves the short dependency chains unscheduled.
#if defined(__GNUC__) && !defined(__clang__)
#define CPATCH_UNROLL _Pragma("GCC unroll 16")
#elif defined(__clang__)
#define CPATCH_UNROLL _Pragma("unroll")
#else
#define CPATCH_UNROLL
#endif

namespace cpatch {
namespace detail {

template <typename S, int P>
class SmallCholesky {
 public:
  using Matrix = Eigen::Matrix<S, P, P>;
  using Vector = Eigen::Matrix<S, P, 1>;

  /// Factors A from its lower triangle; false when a pivot is not positive
  /// or not finite (A is not numerically positive definite).
  bool compute(const Matrix& A) {
    CPATCH_UNROLL
    for (int j = 0; j < P; ++j) {
      // W(i, j) = L(i, j) D(j) for the rows below, kept in the upper
      // triangle's mirror entry (j, i) while column j is formed.
      S d = A(j, j);
      for (int k = 0; k < j; ++k) d -= L_(j, k) * L_(k, j);
      if (!(d > S(0)) || !std::isfinite(d)) return false;
      const S inv = S(1) / d;
      inv_d_[j] = inv;
      CPATCH_UNROLL
      for (int i = j + 1; i < P; ++i) {
        S w = A(i, j);
        for (int k = 0; k < j; ++k) w -= L_(i, k) * L_(k, j);
        L_(j, i) = w;  // L(i, j) D(j)
        L_(i, j) = w * inv;
      }
    }
    return true;
  }

  /// Overwrites b with the solution x of A x = b.
  void solve_in_place(Vector& b) const {
    CPATCH_UNROLL
    for (int i = 0; i < P; ++i) {
      S v = b[i];
      for (int k = 0; k < i; ++k) v -= L_(i, k) * b[k];
      b[i] = v;
    }
    for (int i = 0; i < P; ++i) b[i] *= inv_d_[i];
    CPATCH_UNROLL
    for (int i = P - 1; i >= 0; --i) {
      S v = b[i];
      for (int k = i + 1; k < P; ++k) v -= L_(k, i) * b[k];
      b[i] = v;
    }
  }

  /// A^-1 = L^-T D^-1 L^-1, symmetric by construction. The columns of L^-1
  /// are independent of each other, unlike P solves against unit vectors.
  Matrix inverse() const {
    Matrix M = Matrix::Identity();  // L^-1, unit lower triangle
    CPATCH_UNROLL
    for (int j = 0; j < P; ++j) {
      for (int i = j + 1; i < P; ++i) {
        S s = L_(i, j);
        for (int k = j + 1; k < i; ++k) s += L_(i, k) * M(k, j);
        M(i, j) = -s;
      }
    }
    Matrix inv;
    CPATCH_UNROLL
    for (int i = 0; i < P; ++i) {
      for (int j = i; j < P; ++j) {
        S s = S(0);
        for (int k = j; k < P; ++k) s += M(k, i) * inv_d_[k] * M(k, j);
        inv(i, j) = inv(j, i) = s;
      }
    }
    return inv;
  }

 private:
  // Left uninitialised (zeroing them cost a tenth of a factorisation):
  // compute() writes every entry the other members read.
  Matrix L_;      ///< L below the diagonal, L D above it (mirrored); the diagonal is unused
  Vector inv_d_;  ///< 1 / D
};

}  // namespace detail

/// The inverse of a small symmetric positive definite matrix; false (and
/// `inv` untouched) when it is not numerically positive definite.
template <typename S, int P>
bool spd_inverse(const Eigen::Matrix<S, P, P>& A, Eigen::Matrix<S, P, P>& inv) {
  detail::SmallCholesky<S, P> chol;
  if (!chol.compute(A)) return false;
  inv = chol.inverse();
  return true;
}

}  // namespace cpatch
