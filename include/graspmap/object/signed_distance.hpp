#pragma once
/// Distance queries against a triangle mesh (CGAL AABB tree behind a small interface so that
/// CGAL headers stay in one translation unit).

#include <Eigen/Core>
#include <memory>

#include "graspmap/object/mesh.hpp"

namespace graspmap::object {

class MeshDistance {
 public:
  /// Builds the AABB tree. `closed` says whether the mesh bounds a solid (watertight); the
  /// inside test and the signed distance need it and throw std::logic_error otherwise.
  MeshDistance(const TriangleMesh& mesh, bool closed);
  ~MeshDistance();
  MeshDistance(MeshDistance&&) noexcept;
  MeshDistance& operator=(MeshDistance&&) noexcept;
  MeshDistance(const MeshDistance&) = delete;
  MeshDistance& operator=(const MeshDistance&) = delete;

  /// Unsigned distance to the surface (m). Thread-safe.
  [[nodiscard]] double distance(const Eigen::Vector3d& p) const;
  /// Closest point on the surface.
  [[nodiscard]] Eigen::Vector3d closestPoint(const Eigen::Vector3d& p) const;
  /// Inside the solid (ray parity, majority of three non-axis-aligned rays). Needs closed().
  [[nodiscard]] bool inside(const Eigen::Vector3d& p) const;
  /// Negative inside, positive outside. Needs closed().
  [[nodiscard]] double signedDistance(const Eigen::Vector3d& p) const;
  /// Number of intersecting pairs of faces that share no vertex (by index or position) or only
  /// one (then counted when an opposite edge crosses the other face). CGAL box intersection
  /// with exact predicates.
  [[nodiscard]] std::size_t selfIntersections() const;
  [[nodiscard]] bool closed() const { return closed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool closed_ = false;
};

}  // namespace graspmap::object
