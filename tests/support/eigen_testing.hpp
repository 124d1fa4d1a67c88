#pragma once
// Eigen comparisons with tolerance for GoogleTest (after FCL's test/eigen_matrix_compare.h):
//   EXPECT_EIGEN_NEAR(a, b, tol)  vectors and matrices of equal size, |a - b| <= tol (Euclidean /
//                                 Frobenius norm of the difference; tol = 0: exactly equal)
//   EXPECT_QUAT_NEAR(a, b, tol)   quaternions as rotations: q and -q are the same rotation, so
//                                 min(|a - b|, |a + b|) <= tol over the (x, y, z, w) coefficients
// Both are non-fatal, print the expressions, the values and the difference, and accept `<<`
// messages; ASSERT_EIGEN_NEAR / ASSERT_QUAT_NEAR stop the test. eigenNear() / quatNear() return
// the assertion result (for EXPECT_TRUE with braced initialisers: eigenNear(v, {1, 2, 3}, tol)).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <sstream>
#include <string>

namespace graspmap::test {

namespace detail {

template <class M>
std::string eigenText(const Eigen::MatrixBase<M>& m) {
  std::ostringstream s;
  s.precision(17);
  if (m.cols() == 1) {
    s << "(" << m.transpose() << ")";
  } else {
    s << "\n" << m << "\n";
  }
  return s.str();
}

template <class Q>
std::string quatText(const Eigen::QuaternionBase<Q>& q) {
  std::ostringstream s;
  s.precision(17);
  s << "(w " << q.w() << ", x " << q.x() << ", y " << q.y() << ", z " << q.z() << ")";
  return s.str();
}

struct EigenNearFormat {
  template <class A, class B>
  ::testing::AssertionResult operator()(const char* ea, const char* eb, const char* /*etol*/,
                                        const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                        double tol) const {
    if (a.rows() != b.rows() || a.cols() != b.cols()) {
      return ::testing::AssertionFailure() << ea << " is " << a.rows() << "x" << a.cols() << " but " << eb << " is "
                                           << b.rows() << "x" << b.cols();
    }
    const double diff = (a - b).norm();
    if (diff <= tol) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << ea << " = " << eigenText(a) << " vs " << eb << " = " << eigenText(b)
                                         << ": |diff| = " << diff << " > " << tol;
  }
};

struct QuatNearFormat {
  template <class A, class B>
  ::testing::AssertionResult operator()(const char* ea, const char* eb, const char* /*etol*/,
                                        const Eigen::QuaternionBase<A>& a, const Eigen::QuaternionBase<B>& b,
                                        double tol) const {
    const double diff = std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
    if (diff <= tol) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << ea << " = " << quatText(a) << " vs " << eb << " = " << quatText(b)
                                         << ": |diff| up to sign = " << diff << " > " << tol;
  }
};

}  // namespace detail

/// |a - b| <= tol; b converts to a's plain type, so braced initialisers work: eigenNear(p, {0, 1, 0}, 1e-12).
template <class A>
::testing::AssertionResult eigenNear(const Eigen::MatrixBase<A>& a, const typename A::PlainObject& b, double tol) {
  return detail::EigenNearFormat{}("actual", "expected", "tol", a, b, tol);
}

/// Quaternions as rotations (q ~ -q).
template <class A, class B>
::testing::AssertionResult quatNear(const Eigen::QuaternionBase<A>& a, const Eigen::QuaternionBase<B>& b, double tol) {
  return detail::QuatNearFormat{}("actual", "expected", "tol", a, b, tol);
}

}  // namespace graspmap::test

#define EXPECT_EIGEN_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::graspmap::test::detail::EigenNearFormat{}, a, b, tol)
#define ASSERT_EIGEN_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::graspmap::test::detail::EigenNearFormat{}, a, b, tol)
#define EXPECT_QUAT_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::graspmap::test::detail::QuatNearFormat{}, a, b, tol)
#define ASSERT_QUAT_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::graspmap::test::detail::QuatNearFormat{}, a, b, tol)
