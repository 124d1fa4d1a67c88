#pragma once
// Test shapes that the library does not ship: a torus (non-convex, closed) with its exact normals.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "graspmap/object/mesh.hpp"

namespace graspmap::test {

/// Torus about z: tube radius r around the circle of radius R in the xy plane, outward faces.
inline object::TriangleMesh makeTorus(double R, double r, int nu = 96, int nv = 48) {
  object::TriangleMesh m;
  for (int i = 0; i < nu; ++i) {
    const double u = 2.0 * std::numbers::pi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2.0 * std::numbers::pi * j / nv;
      m.vertices.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.faces.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.faces.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return m;
}

/// Exact outward normal of that torus at (near) p.
inline Eigen::Vector3d torusNormal(const Eigen::Vector3d& p, double R) {
  const Eigen::Vector2d xy = p.head<2>();
  const Eigen::Vector3d core = xy.norm() > 0 ? Eigen::Vector3d(R * xy.x() / xy.norm(), R * xy.y() / xy.norm(), 0.0)
                                             : Eigen::Vector3d(R, 0, 0);
  return (p - core).normalized();
}

}  // namespace graspmap::test
