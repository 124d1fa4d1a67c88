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
#include <utility>  // std::swap

namespace graspmap::hand::detail {

/// Solves A x = b for a symmetric 3 x 3 A (only its lower triangle is read; a[r][c], r >= c).
/// Returns false, leaving x alone, where Eigen would take its all-zero-diagonal path (every
/// diagonal entry 0 or NaN): the caller then asks Eigen.
inline bool ldltSolve3(const double (&a)[3][3], const double (&b)[3], double (&x)[3]) {
  // Eigen's in-place transpositions amount to factorising the permuted matrix B = A(p, p) without
  // pivoting: its pivot at step k is the largest |diagonal| among the entries not yet pivoted (their
  // diagonal entries are not updated before their own step), the first in the current order of
  // equals, and every entry then sees the same operations. So p is found first, B's entries are
  // read through it, and the factorisation runs in registers.
  int p[3] = {0, 1, 2};
  for (int k = 0; k < 2; ++k) {
    int big = k;
    double best = std::abs(a[p[k]][p[k]]);
    for (int i = k + 1; i < 3; ++i) {
      const double v = std::abs(a[p[i]][p[i]]);
      if (v > best) {
        best = v;
        big = i;
      }
    }
    std::swap(p[k], p[big]);
  }
  const auto B = [&](int r, int c) { return p[r] >= p[c] ? a[p[r]][p[c]] : a[p[c]][p[r]]; };
  double m00 = B(0, 0), m10 = B(1, 0), m20 = B(2, 0), m11 = B(1, 1), m21 = B(2, 1), m22 = B(2, 2);
  // k = 0
  if (!(std::abs(m00) > 0.0)) return false;  // Eigen's all-zero-diagonal path
  m10 /= m00;
  m20 /= m00;
  // k = 1
  {
    const double t0 = m00 * m10;
    m11 -= m10 * t0;
    m21 -= m20 * t0;
    if (std::abs(m11) > 0.0) m21 /= m11;
  }
  // k = 2
  {
    const double t0 = m00 * m20, t1 = m11 * m21;
    m22 -= m20 * t0 + m21 * t1;
  }
  double y0 = b[p[0]], y1 = b[p[1]], y2 = b[p[2]];
  // Unit lower, by columns (a zero entry updates nothing).
  if (y0 != 0.0) {
    y1 -= y0 * m10;
    y2 -= y0 * m20;
  }
  if (y1 != 0.0) y2 -= y1 * m21;
  // D's pseudo-inverse.
  constexpr double tiny = std::numeric_limits<double>::min();
  y0 = std::abs(m00) > tiny ? y0 / m00 : 0.0;
  y1 = std::abs(m11) > tiny ? y1 / m11 : 0.0;
  y2 = std::abs(m22) > tiny ? y2 / m22 : 0.0;
  // Unit upper (L^T), by rows.
  y1 -= m21 * y2;
  y0 -= m10 * y1 + m20 * y2;
  x[p[0]] = y0;
  x[p[1]] = y1;
  x[p[2]] = y2;
  return true;
}

}  // namespace graspmap::hand::detail
