#pragma once
/// Deterministic, uniform sets of hand orientations on SO(3).

#include <Eigen/Geometry>
#include <vector>

namespace graspmap::map {

/// Super-Fibonacci spiral (Alexa, CVPR 2022): n unit quaternions, low-discrepancy and uniform
/// with respect to the Haar measure; a pure function of n. Stored with w >= 0.
[[nodiscard]] std::vector<Eigen::Quaterniond> superFibonacci(int n);

/// Largest angle from an orientation of the set to its nearest neighbour in the set (rad),
/// brute force: the "neighbouring orientations differ by at most" figure.
[[nodiscard]] double maxNearestNeighbourAngle(const std::vector<Eigen::Quaterniond>& q);

/// Smallest n of the spiral whose maxNearestNeighbourAngle is at most `angle` (rad), searched
/// over n from 8 upwards in steps of ~5 %; throws InputError for angles below 5 degrees.
[[nodiscard]] int orientationsForSpacing(double angle);

}  // namespace graspmap::map
