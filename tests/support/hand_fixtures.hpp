#pragma once
#include <string>

#include "graspmap/core/random.hpp"
#include "graspmap/hand/hand_model.hpp"
#include "graspmap/io/hand_yaml.hpp"

namespace graspmap::test {

inline hand::HandModel dlrHand() { return io::loadHandYaml(std::string(GRASPMAP_SOURCE_DIR) + "/config/hands/dlr_hit_ii.yaml"); }

/// Actuated joint values drawn uniformly within the finger's limits.
inline Eigen::VectorXd randomJoints(const hand::Finger& f, SplitMix64& rng) {
  const Eigen::VectorXd lo = f.lowerLimits(), hi = f.upperLimits();
  Eigen::VectorXd q(f.dofs());
  for (int i = 0; i < f.dofs(); ++i) q[i] = lo[i] + rng.uniform() * (hi[i] - lo[i]);
  return q;
}

/// Planar two-link finger: joint 1 at the origin about z, joint 2 at (L1, 0, 0) about z, tip at (L2, 0, 0).
inline hand::Finger planarFinger(double L1, double L2) {
  hand::Finger f;
  f.name = "planar";
  hand::Joint j1;
  j1.name = "j1";
  j1.lower = -1.5;
  j1.upper = 1.5;
  hand::Joint j2 = j1;
  j2.name = "j2";
  j2.origin.translation() = Eigen::Vector3d(L1, 0, 0);
  j2.lower = 0.0;
  j2.upper = 2.0;
  f.joints = {j1, j2};
  f.actuated = {0, 1};
  f.tip = Eigen::Vector3d(L2, 0, 0);
  return f;
}

}  // namespace graspmap::test
