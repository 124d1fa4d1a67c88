#include "capsule_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "graspmap/collision/hand_collision.hpp"

namespace graspmap::collision::detail {

double pointSegmentDistanceSquared(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((x - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (a + t * d - x).squaredNorm();
}

double pointTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a;
  if (!(ab.cross(ac).squaredNorm() > 0.0)) {  // degenerate: the triangle is its edges
    return std::min({pointSegmentDistanceSquared(p, a, b), pointSegmentDistanceSquared(p, b, c),
                     pointSegmentDistanceSquared(p, c, a)});
  }
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();  // vertex a
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();  // vertex b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (a + (d1 / (d1 - d3)) * ab - p).squaredNorm();  // edge ab
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();  // vertex c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (a + (d2 / (d2 - d6)) * ac - p).squaredNorm();  // edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {  // edge bc
    return (b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b) - p).squaredNorm();
  }
  const double denom = 1.0 / (va + vb + vc);  // inside the face
  return (a + ab * (vb * denom) + ac * (vc * denom) - p).squaredNorm();
}

double segmentTriangleDistanceSquared(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Does the segment cross the triangle? Its end points on strictly opposite sides of the plane
  // (or one on it), and the crossing point inside the three edges.
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double dp = n.dot(p - a), dq = n.dot(q - a);
  if ((dp <= 0.0 && dq >= 0.0) || (dp >= 0.0 && dq <= 0.0)) {
    if (dp != dq) {
      const Eigen::Vector3d x = p + (dp / (dp - dq)) * (q - p);
      if (n.dot((b - a).cross(x - a)) >= 0.0 && n.dot((c - b).cross(x - b)) >= 0.0 &&
          n.dot((a - c).cross(x - c)) >= 0.0 && n.squaredNorm() > 0.0) {
        return 0.0;
      }
    }
  }
  double d = std::min(pointTriangleDistanceSquared(p, a, b, c), pointTriangleDistanceSquared(q, a, b, c));
  for (const auto& [u, v] : {std::pair{&a, &b}, std::pair{&b, &c}, std::pair{&c, &a}}) {
    const double e = segmentDistance(p, q, *u, *v);
    d = std::min(d, e * e);
  }
  return d;
}

TriangleTree::TriangleTree(const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<std::array<std::uint32_t, 3>>& faces) {
  tris_.reserve(faces.size());
  std::vector<Eigen::Vector3d> centroids;
  centroids.reserve(faces.size());
  for (const auto& f : faces) {
    tris_.push_back({vertices[f[0]], vertices[f[1]], vertices[f[2]]});
    centroids.push_back((vertices[f[0]] + vertices[f[1]] + vertices[f[2]]) / 3.0);
  }
  if (!tris_.empty()) {
    nodes_.reserve(2 * tris_.size());
    build(0, static_cast<std::uint32_t>(tris_.size()), centroids);
  }
}

std::uint32_t TriangleTree::build(std::uint32_t first, std::uint32_t count, std::vector<Eigen::Vector3d>& centroids) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, cbox;
  for (std::uint32_t i = first; i < first + count; ++i) {
    for (const auto& v : tris_[i]) box.extend(v);
    cbox.extend(centroids[i]);
  }
  nodes_[index].lo = box.min();
  nodes_[index].hi = box.max();
  constexpr std::uint32_t kLeaf = 4;
  int axis = 0;
  cbox.sizes().maxCoeff(&axis);
  if (count <= kLeaf || !(cbox.sizes()[axis] > 0.0)) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  // Median split on the centroids' longest axis (ties by index: the tree is deterministic).
  std::vector<std::uint32_t> order(count);
  std::iota(order.begin(), order.end(), first);
  const std::uint32_t half = count / 2;
  std::nth_element(order.begin(), order.begin() + half, order.end(), [&](std::uint32_t x, std::uint32_t y) {
    return centroids[x][axis] < centroids[y][axis] || (centroids[x][axis] == centroids[y][axis] && x < y);
  });
  std::vector<std::array<Eigen::Vector3d, 3>> t(count);
  std::vector<Eigen::Vector3d> c(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    t[k] = tris_[order[k]];
    c[k] = centroids[order[k]];
  }
  std::copy(t.begin(), t.end(), tris_.begin() + first);
  std::copy(c.begin(), c.end(), centroids.begin() + first);
  build(first, half, centroids);
  const std::uint32_t right = build(first + half, count - half, centroids);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

bool TriangleTree::anyWithin(const Eigen::Vector3d& p, const Eigen::Vector3d& q, double r) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3d slo = p.cwiseMin(q).array() - r, shi = p.cwiseMax(q).array() + r;
  const double r2 = r * r;
  std::uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& nd = nodes_[stack[--top]];
    // The segment's box grown by r must overlap the node's box ...
    if ((nd.lo.array() > shi.array()).any() || (nd.hi.array() < slo.array()).any()) continue;
    // ... and the axis must come within r of the box's bounding sphere.
    const Eigen::Vector3d centre = 0.5 * (nd.lo + nd.hi);
    const double reach = 0.5 * (nd.hi - nd.lo).norm() + r;
    if (pointSegmentDistanceSquared(centre, p, q) > reach * reach) continue;
    if (nd.count > 0) {
      for (std::uint32_t i = nd.first; i < nd.first + nd.count; ++i) {
        const auto& t = tris_[i];
        const Eigen::Vector3d tlo = t[0].cwiseMin(t[1]).cwiseMin(t[2]), thi = t[0].cwiseMax(t[1]).cwiseMax(t[2]);
        if ((tlo.array() > shi.array()).any() || (thi.array() < slo.array()).any()) continue;
        if (segmentTriangleDistanceSquared(p, q, t[0], t[1], t[2]) <= r2) return true;
      }
      continue;
    }
    const auto self = static_cast<std::uint32_t>(&nd - nodes_.data());
    // A median split keeps the depth at log2 of the triangles: 128 levels are never reached.
    if (top + 2 > 128) throw std::logic_error("TriangleTree: the tree is deeper than its traversal stack");
    stack[top++] = nd.first;  // right child
    stack[top++] = self + 1;  // left child, visited first
  }
  return false;
}

double TriangleTree::distanceCapped(const Eigen::Vector3d& p, double cap) const {
  double best = cap * cap;
  if (nodes_.empty()) return cap;
  auto boxDistanceSquared = [&](const Node& nd) { return (nd.lo - p).cwiseMax(p - nd.hi).cwiseMax(0.0).squaredNorm(); };
  // The stack keeps each node with its box distance, computed once when its parent orders it.
  std::uint32_t stack[128];
  double dist[128];
  int top = 0;
  stack[top] = 0;
  dist[top++] = boxDistanceSquared(nodes_[0]);
  while (top > 0) {
    --top;
    if (dist[top] > best) continue;
    const Node& nd = nodes_[stack[top]];
    if (nd.count > 0) {
      for (std::uint32_t i = nd.first; i < nd.first + nd.count; ++i)
        best = std::min(best, pointTriangleDistanceSquared(p, tris_[i][0], tris_[i][1], tris_[i][2]));
      continue;
    }
    if (top + 2 > 128) throw std::logic_error("TriangleTree: the tree is deeper than its traversal stack");
    const auto left = static_cast<std::uint32_t>(&nd - nodes_.data()) + 1, right = nd.first;
    const double dl = boxDistanceSquared(nodes_[left]), dr = boxDistanceSquared(nodes_[right]);
    const bool left_first = dl <= dr;
    stack[top] = left_first ? right : left;  // the farther child waits
    dist[top++] = left_first ? dr : dl;
    stack[top] = left_first ? left : right;
    dist[top++] = left_first ? dl : dr;
  }
  return std::sqrt(best);
}

}  // namespace graspmap::collision::detail
