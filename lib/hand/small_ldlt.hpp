#pragma once
/// The 3 x 3 symmetric solve of the fingers' Levenberg-Marquardt step, without Eigen's dynamic
/// LDLT machinery (private to lib/hand; tests/hand reaches it).
///
/// It is Eigen 3.4's LDLT<Lower> (diagonal pivoting, ldlt_inplace<Lower>::unblocked) and its solve
/// (_solve_impl_transposed: the transpositions, the unit-lower solve column by column, D's
/// pseudo-inverse, the unit-upper solve row by row, the transpositions back), step for step: the
/// same operations on the same values in the same order, so the same bits — a map's q_goal does
/// not change. Without FMA contraction (the build targets baseline x86-64) each a * b + c rounds
/// twice, as Eigen's kernels do. The test `SmallLdlt.SameBitsAsEigensLdlt` compares the two on
/// millions of matrices, the LM's own among them.

#include <cmath>
#include <limits>
#include <utility>

namespace graspmap::hand::detail {

/// Solves A x = b for a symmetric 3 x 3 A (only its lower triangle is read; a[r][c], r >= c).
/// Returns false, leaving x alone, where Eigen would take its all-zero-diagonal path (every
/// diagonal entry 0 or NaN): the caller then asks Eigen.
inline bool ldltSolve3(const double (&a)[3][3], const double (&b)[3], double (&x)[3]) {
  double m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c <= r; ++c) m[r][c] = a[r][c];
  int tr[3];
  for (int k = 0; k < 3; ++k) {
    // The largest |diagonal| from k on (the first of equals, as Eigen's maxCoeff).
    int big = k;
    double best = std::abs(m[k][k]);
    for (int i = k + 1; i < 3; ++i) {
      const double v = std::abs(m[i][i]);
      if (v > best) {
        best = v;
        big = i;
      }
    }
    tr[k] = big;
    if (big != k) {  // the transposition on the lower triangle
      for (int c = 0; c < k; ++c) std::swap(m[k][c], m[big][c]);
      for (int r = big + 1; r < 3; ++r) std::swap(m[r][k], m[r][big]);
      std::swap(m[k][k], m[big][big]);
      for (int i = k + 1; i < big; ++i) std::swap(m[i][k], m[big][i]);
    }
    if (k == 1) {
      const double t0 = m[0][0] * m[1][0];
      m[1][1] -= m[1][0] * t0;
      m[2][1] -= m[2][0] * t0;
    } else if (k == 2) {
      const double t0 = m[0][0] * m[2][0], t1 = m[1][1] * m[2][1];
      m[2][2] -= m[2][0] * t0 + m[2][1] * t1;
    }
    const double akk = m[k][k];
    const bool valid = std::abs(akk) > 0.0;
    if (k == 0 && !valid) return false;
    if (valid)
      for (int r = k + 1; r < 3; ++r) m[r][k] /= akk;
  }
  double y[3] = {b[0], b[1], b[2]};
  for (int k = 0; k < 3; ++k)
    if (tr[k] != k) std::swap(y[k], y[tr[k]]);
  // Unit lower, by columns (a zero entry updates nothing).
  if (y[0] != 0.0) {
    y[1] -= y[0] * m[1][0];
    y[2] -= y[0] * m[2][0];
  }
  if (y[1] != 0.0) y[2] -= y[1] * m[2][1];
  // D's pseudo-inverse.
  for (int i = 0; i < 3; ++i) {
    if (std::abs(m[i][i]) > std::numeric_limits<double>::min()) {
      y[i] /= m[i][i];
    } else {
      y[i] = 0.0;
    }
  }
  // Unit upper (L^T), by rows.
  y[1] -= m[2][1] * y[2];
  y[0] -= m[1][0] * y[1] + m[2][0] * y[2];
  for (int k = 2; k >= 0; --k)
    if (tr[k] != k) std::swap(y[k], y[tr[k]]);
  x[0] = y[0];
  x[1] = y[1];
  x[2] = y[2];
  return true;
}

}  // namespace graspmap::hand::detail
