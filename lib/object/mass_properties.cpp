#include "graspmap/object/mass_properties.hpp"

namespace graspmap::object {

MassProperties massProperties(const TriangleMesh& mesh) {
  MassProperties mp;
  // Reference point: the first vertex, for accuracy far from the origin.
  const Eigen::Vector3d o = mesh.vertices.empty() ? Eigen::Vector3d::Zero() : mesh.vertices.front();
  double vol6 = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  Eigen::Vector3d area_moment = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]] - o, b = mesh.vertices[f[1]] - o, c = mesh.vertices[f[2]] - o;
    const double v6 = a.dot(b.cross(c));  // 6 x signed volume of tetrahedron (o, a, b, c)
    vol6 += v6;
    moment += v6 * (a + b + c) / 4.0;  // tetra centroid = (o + a + b + c)/4 with o = 0
    const double A = 0.5 * (b - a).cross(c - a).norm();
    area += A;
    area_moment += A * (a + b + c) / 3.0;
  }
  mp.signed_volume = vol6 / 6.0;
  mp.center_of_mass = vol6 != 0.0 ? Eigen::Vector3d(o + moment / vol6) : o;
  mp.area = area;
  mp.surface_centroid = area > 0.0 ? Eigen::Vector3d(o + area_moment / area) : o;
  return mp;
}

}  // namespace graspmap::object
