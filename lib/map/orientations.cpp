#include "graspmap/map/orientations.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::map {

std::vector<Eigen::Quaterniond> superFibonacci(int n) {
  if (n < 1 || n > 10'000'000) throw InputError("orientations = " + std::to_string(n) + ": must be in [1, 1e7]");
  const double phi = std::sqrt(2.0);
  const double psi = 1.533751168755204288118041;  // root of x^4 = x + 4 (Alexa 2022)
  std::vector<Eigen::Quaterniond> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double s = i + 0.5;
    const double r = std::sqrt(s / n), R = std::sqrt(1.0 - s / n);
    const double alpha = 2.0 * std::numbers::pi * s / phi, beta = 2.0 * std::numbers::pi * s / psi;
    Eigen::Quaterniond q(R * std::cos(beta), r * std::sin(alpha), r * std::cos(alpha), R * std::sin(beta));
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    out.push_back(q);
  }
  return out;
}

double maxNearestNeighbourAngle(const std::vector<Eigen::Quaterniond>& q) {
  double worst = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    double best_dot = -1.0;
    for (std::size_t j = 0; j < q.size(); ++j)
      if (j != i) best_dot = std::max(best_dot, std::abs(q[i].dot(q[j])));
    worst = std::max(worst, 2.0 * std::acos(std::min(1.0, best_dot)));
  }
  return worst;
}

int orientationsForSpacing(double angle) {
  if (!(angle >= 5.0 * std::numbers::pi / 180.0) || !std::isfinite(angle)) {
    throw InputError("orientation spacing = " + numberText(angle) + " rad: must be >= 5 degrees");
  }
  for (int n = 8;; n = std::max(n + 1, static_cast<int>(n * 1.05))) {
    if (maxNearestNeighbourAngle(superFibonacci(n)) <= angle) return n;
  }
}

}  // namespace graspmap::map
