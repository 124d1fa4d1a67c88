#include "small_ldlt.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <bit>
#include <cstdint>
#include <limits>
#include <string>

#include "graspmap/core/random.hpp"

using graspmap::SplitMix64;
using graspmap::hand::detail::ldltSolve3;

namespace {

// The type the finger IK solves with (refinePositionIk): Eigen's dynamic LDLT path.
using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;
using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;

/// Solves with both; true when ldltSolve3 declined (Eigen's all-zero-diagonal path).
bool compare(const Mat& A, const Vec& b, const std::string& where) {
  const double a[3][3] = {{A(0, 0), A(0, 1), A(0, 2)}, {A(1, 0), A(1, 1), A(1, 2)}, {A(2, 0), A(2, 1), A(2, 2)}};
  const double rhs[3] = {b[0], b[1], b[2]};
  double x[3] = {7.0, 7.0, 7.0};
  if (!ldltSolve3(a, rhs, x)) return true;
  const Vec e = A.ldlt().solve(b);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x[k]), std::bit_cast<std::uint64_t>(e[k]))
        << where << ", entry " << k << ": " << x[k] << " against Eigen's " << e[k];
  return false;
}

}  // namespace

// The Levenberg-Marquardt matrices (J^T J + lambda scale I, held joints as unit rows) and harder
// ones (indefinite, singular, ties on the diagonal, zeros and negative zeros in b): the same bits
// as Eigen's LDLT in every case, pivoting included.
TEST(SmallLdlt, SameBitsAsEigensLdlt) {
  SplitMix64 rng(31);
  int declined = 0;
  for (int t = 0; t < 400000; ++t) {
    const std::string where = "case " + std::to_string(t);
    Mat A(3, 3);
    Vec b(3);
    const int kind = t % 5;
    if (kind <= 1) {  // the LM's matrices
      Eigen::Matrix3d J;
      for (int k = 0; k < 9; ++k) J(k) = 0.05 * (2.0 * rng.uniform() - 1.0);
      A = J.transpose() * J;
      const double scale = std::max(A.diagonal().maxCoeff(), 1e-12);
      const double lambda = std::pow(10.0, -9.0 + 12.0 * rng.uniform());
      for (int k = 0; k < 3; ++k) A(k, k) += lambda * scale;
      if (kind == 1) {  // a held joint
        const int h = static_cast<int>(rng.uniform() * 3) % 3;
        A.row(h).setZero();
        A.col(h).setZero();
        A(h, h) = 1.0;
      }
    } else if (kind == 2) {  // symmetric, indefinite, any scale
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c <= r; ++c)
          A(r, c) = A(c, r) = std::ldexp(2.0 * rng.uniform() - 1.0, -20 + static_cast<int>(rng.uniform() * 40));
    } else if (kind == 3) {  // ties on the diagonal, and exact zeros
      const double d = rng.uniform() < 0.5 ? 1.0 : 0.25;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c <= r; ++c) A(r, c) = A(c, r) = r == c ? d : (rng.uniform() < 0.5 ? 0.0 : 0.3 * rng.uniform());
    } else {  // singular: rank 1 or 2, some diagonal entries zero
      Eigen::Vector3d u(rng.uniform(), rng.uniform(), rng.uniform()), v(rng.uniform(), 0.0, rng.uniform());
      Eigen::Matrix3d S = u * u.transpose();
      if (rng.uniform() < 0.5) S += v * v.transpose();
      A = S;
      if (rng.uniform() < 0.3) {
        const int z = static_cast<int>(rng.uniform() * 3) % 3;
        A.row(z).setZero();
        A.col(z).setZero();
      }
    }
    for (int k = 0; k < 3; ++k) {
      const double u = rng.uniform();
      b[k] = u < 0.1 ? 0.0 : (u < 0.15 ? -0.0 : 2.0 * rng.uniform() - 1.0);
    }
    declined += compare(A, b, where) ? 1 : 0;
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_EQ(declined, 0);
}

// Where Eigen takes its all-zero-diagonal path, the small solve declines (the caller asks Eigen).
TEST(SmallLdlt, DeclinesTheAllZeroDiagonal) {
  Mat A = Mat::Zero(3, 3);
  A(1, 0) = A(0, 1) = 0.5;
  Vec b(3);
  b << 1.0, 2.0, 3.0;
  EXPECT_TRUE(compare(A, b, "zero diagonal"));
  A(2, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(compare(A, b, "NaN and zeros on the diagonal"));
  A(2, 2) = 1e-300;
  EXPECT_FALSE(compare(A, b, "a tiny diagonal entry"));
}
