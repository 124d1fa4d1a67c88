#pragma once
// Private to lib/collision: the exact capsule-against-triangles test of the hand's phalanges.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

namespace graspmap::collision::detail {

/// Squared distance between the segment [p, q] and the triangle (a, b, c), to round-off: zero
/// when the segment crosses the triangle, else the smallest of the segment's distances to the
/// three edges and of its end points' distances to the triangle (the closest pair of two convex
/// sets has a point on a face of one of them; Ericson, Real-Time Collision Detection, 5.1).
[[nodiscard]] double segmentTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                                                    const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                    const Eigen::Vector3d& c);

/// Squared distance from the point x to the segment [a, b] (a point when a = b).
[[nodiscard]] double pointSegmentDistanceSquared(const Eigen::Vector3d& x, const Eigen::Vector3d& a,
                                                 const Eigen::Vector3d& b);

/// Squared distance from the point p to the triangle (a, b, c) (Ericson 5.1.5, by Voronoi regions).
[[nodiscard]] double pointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// A bounding-box tree over a mesh's triangles answering "does a capsule meet the surface?": a
/// node is skipped when the capsule's axis is certainly farther than the radius from its box
/// (the box grown by r misses the segment's box, or the distance from the segment to the box's
/// centre exceeds r plus the box's half diagonal); the leaves' triangles are tested exactly.
/// Immutable after construction; queries are thread-safe.
class TriangleTree {
 public:
  TriangleTree() = default;
  TriangleTree(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<std::uint32_t, 3>>& faces);

  /// Some triangle lies within r of the segment [p, q] (touching counts).
  [[nodiscard]] bool anyWithin(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double r) const;
  /// min(distance from p to the nearest triangle, cap) (exact to round-off; nodes whose box lies
  /// farther than the best so far are skipped, the nearer child first).
  [[nodiscard]] double distanceCapped(const Eigen::Vector3d& p, double cap) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    std::uint32_t first = 0;  ///< leaf: first triangle; inner: the right child (left is this + 1)
    std::uint32_t count = 0;  ///< triangles of a leaf; 0 for an inner node
  };
  std::uint32_t build(std::uint32_t first, std::uint32_t count, std::vector<Eigen::Vector3d>& centroids);

  std::vector<std::array<Eigen::Vector3d, 3>> tris_;
  std::vector<Node> nodes_;
};

}  // namespace graspmap::collision::detail
