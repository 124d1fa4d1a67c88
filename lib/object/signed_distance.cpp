// The only translation unit that includes CGAL (slow headers, -frounding-math).
#include "graspmap/object/signed_distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace graspmap::object {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Ray = K::Ray_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point toCgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

struct MeshDistance::Impl {
  std::vector<Triangle> triangles;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::vector<Eigen::Vector3d> vertices;
  Tree tree;
};

MeshDistance::MeshDistance(const TriangleMesh& mesh, bool closed) : impl_(std::make_unique<Impl>()), closed_(closed) {
  impl_->triangles.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) {
    impl_->triangles.emplace_back(toCgal(mesh.vertices[f[0]]), toCgal(mesh.vertices[f[1]]), toCgal(mesh.vertices[f[2]]));
  }
  impl_->faces = mesh.faces;
  impl_->vertices = mesh.vertices;
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  impl_->tree.accelerate_distance_queries();
}

MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;
MeshDistance& MeshDistance::operator=(MeshDistance&&) noexcept = default;

double MeshDistance::distance(const Eigen::Vector3d& p) const {
  return std::sqrt(CGAL::to_double(impl_->tree.squared_distance(toCgal(p))));
}

Eigen::Vector3d MeshDistance::closestPoint(const Eigen::Vector3d& p) const {
  const Point c = impl_->tree.closest_point(toCgal(p));
  return {c.x(), c.y(), c.z()};
}

bool MeshDistance::inside(const Eigen::Vector3d& p) const {
  if (!closed_) throw std::logic_error("inside test needs a closed (watertight) mesh");
  // Three fixed, irrational-ish directions: a ray through an edge or vertex (double counting)
  // is unlikely for all three at once; the majority decides.
  static const Eigen::Vector3d dirs[3] = {Eigen::Vector3d(0.5773502691896258, 0.5345224838248488, 0.6172133998483676),
                                          Eigen::Vector3d(-0.7071067811865476, 0.3090169943749474, -0.6360098247570120),
                                          Eigen::Vector3d(0.2672612419124244, -0.8017837257372732, 0.5345224838248488)};
  int votes = 0;
  const Point src = toCgal(p);
  for (const auto& d : dirs) {
    const Ray ray(src, K::Vector_3(d.x(), d.y(), d.z()));
    const std::size_t hits = impl_->tree.number_of_intersected_primitives(ray);
    votes += (hits % 2 == 1) ? 1 : 0;
  }
  return votes >= 2;
}

double MeshDistance::signedDistance(const Eigen::Vector3d& p) const {
  const double d = distance(p);
  return inside(p) ? -d : d;
}

std::size_t MeshDistance::selfIntersections() const {
  using Box = CGAL::Box_intersection_d::Box_with_handle_d<double, 3, Iterator>;
  std::vector<Box> boxes;
  boxes.reserve(impl_->triangles.size());
  for (auto it = impl_->triangles.begin(); it != impl_->triangles.end(); ++it) boxes.emplace_back(it->bbox(), it);
  const auto base = impl_->triangles.begin();
  std::size_t count = 0;
  auto callback = [&](const Box& a, const Box& b) {
    const auto ia = static_cast<std::size_t>(a.handle() - base), ib = static_cast<std::size_t>(b.handle() - base);
    const auto& fa = impl_->faces[ia];
    const auto& fb = impl_->faces[ib];
    // Vertices are shared by index or by position (distinct vertices at one point).
    const auto& V = impl_->vertices;
    int shared = 0;
    for (auto u : fa)
      for (auto v : fb) shared += (u == v || V[u] == V[v]) ? 1 : 0;
    if (shared >= 2) return;  // neighbours across an edge: touching is expected
    if (shared == 1) {
      // Sharing a vertex: intersect only if the opposite edge of one crosses the other triangle.
      // Test the two edges of each triangle that do not contain the shared vertex.
      auto opposite = [&V](const std::array<std::uint32_t, 3>& f, const std::array<std::uint32_t, 3>& g,
                         const Triangle& tf, const Triangle& tg) {
        for (int k = 0; k < 3; ++k) {
          if (std::find(g.begin(), g.end(), f[k]) != g.end() ||
              std::any_of(g.begin(), g.end(), [&](std::uint32_t x) { return V[x] == V[f[k]]; })) {
            const K::Segment_3 s(tf.vertex((k + 1) % 3), tf.vertex((k + 2) % 3));
            return CGAL::do_intersect(s, tg);
          }
        }
        return false;
      };
      if (opposite(fa, fb, *a.handle(), *b.handle()) || opposite(fb, fa, *b.handle(), *a.handle())) ++count;
      return;
    }
    if (CGAL::do_intersect(*a.handle(), *b.handle())) ++count;
  };
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), callback);
  return count;
}

}  // namespace graspmap::object
