#include "graspmap/object/object_model.hpp"

#include <cmath>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/object/mass_properties.hpp"

namespace graspmap::object {

void ObjectOptions::validate() const {
  if (!(scale > 0.0) || !std::isfinite(scale)) throw InputError("scale = " + numberText(scale) + ": must be a finite number > 0");
  if (!gravity.allFinite() || gravity.norm() < 1e-9) {
    throw InputError("gravity = (" + numberText(gravity.x()) + "," + numberText(gravity.y()) + "," + numberText(gravity.z()) +
                     "): must be a finite non-zero vector");
  }
  if (!(sampling.spacing > 0.0) || !std::isfinite(sampling.spacing)) {
    throw InputError("spacing = " + numberText(sampling.spacing) + ": must be a finite number > 0");
  }
  if (torque_scale && (!(*torque_scale > 0.0) || !std::isfinite(*torque_scale))) {
    throw InputError("torque_scale = " + numberText(*torque_scale) + ": must be a finite number > 0");
  }
  if (normals.k_neighbours < 3) throw InputError("normals.k_neighbours = " + std::to_string(normals.k_neighbours) + ": must be >= 3");
}

double maxDistance(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& c) {
  double m = 0.0;
  for (const auto& p : points) m = std::max(m, (p - c).norm());
  return m;
}

namespace {

void sizeWarning(ObjectModel& m) {
  const double diag = m.bbox.sizes().maxCoeff();
  if (diag > 2.0) {
    m.warnings.push_back(m.name + ": object is " + numberText(diag) +
                         " m across (> 2 m): are the units right? (millimetre files need --scale 0.001)");
  }
}

void finish(ObjectModel& m, const ObjectOptions& opt) {
  const double across = m.bbox.sizes().maxCoeff();
  if (!(across >= 1e-3)) {
    throw InputError(m.name + ": object is " + numberText(across) +
                     " m across (below the 1 mm limit): are the units right? (--scale " + numberText(opt.scale) + ")");
  }
  m.torque_scale = opt.torque_scale ? *opt.torque_scale : maxDistance(m.samples.points, m.center_of_mass);
  if (!(m.torque_scale > 0.0)) throw InputError(m.name + ": torque scale is zero (all samples at the centre of mass)");
  sizeWarning(m);
}

}  // namespace

ObjectModel buildObjectModel(const TriangleMesh& raw, const std::string& name, const ObjectOptions& opt) {
  opt.validate();
  validateMesh(raw, name);
  ObjectModel m;
  m.name = name;
  m.kind = ObjectKind::Mesh;
  m.gravity = opt.gravity.normalized();
  // The file's own vertex indexing decides the topology when it is closed (scanned meshes can
  // have distinct vertices at one position, and welding those would pinch the surface); a mesh
  // that is not closed as indexed (triangle soups such as STL) is welded by position.
  TriangleMesh mesh = removeDegenerateFaces(transformed(raw, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), opt.scale));
  m.topology = analyseTopology(mesh);
  if (!m.topology->watertight()) {
    TriangleMesh welded = weldVertices(mesh);
    MeshTopology wt = analyseTopology(welded);
    if (wt.watertight() || wt.boundary_edges < m.topology->boundary_edges) {
      mesh = std::move(welded);
      m.topology = wt;
    }
  }
  if (mesh.faces.size() < raw.faces.size()) {
    m.warnings.push_back(name + ": dropped " + std::to_string(raw.faces.size() - mesh.faces.size()) +
                         " degenerate face(s)");
  }
  validateMesh(mesh, name);
  m.watertight = m.topology->watertight();
  MassProperties mp = massProperties(mesh);
  if (m.watertight && mp.signed_volume < 0.0) {
    flipFaces(mesh);
    mp = massProperties(mesh);
    m.orientation_flipped = true;
    m.warnings.push_back(name + ": faces were oriented inward; flipped so that normals point outward");
  }
  if (m.watertight && !(mp.signed_volume > 0.0)) {
    m.watertight = false;
    m.warnings.push_back(name + ": closed mesh encloses zero volume");
  }
  auto dist = std::make_shared<MeshDistance>(mesh, m.watertight);
  if (opt.check_self_intersection) m.self_intersections = dist->selfIntersections();
  if (m.self_intersections > 0) {
    m.warnings.push_back(name + ": mesh intersects itself (" + std::to_string(m.self_intersections) +
                         " face pair(s)): volume and centre of mass are those of the surface as given");
  }
  if (m.watertight) {
    m.volume = mp.signed_volume;
    m.center_of_mass = mp.center_of_mass;
    m.center_of_mass_method = "solid";
  } else {
    m.center_of_mass = mp.surface_centroid;
    m.center_of_mass_method = "surface";
    const auto& t = *m.topology;
    m.warnings.push_back(name + ": mesh is not watertight (" + std::to_string(t.boundary_edges) + " boundary, " +
                         std::to_string(t.non_manifold_edges) + " non-manifold, " +
                         std::to_string(t.inconsistent_edges) +
                         " inconsistently oriented edges): no volume; centre of mass approximated by the surface "
                         "centroid; inside tests and signed distance unavailable");
  }
  if (m.topology->components > 1) {
    m.warnings.push_back(name + ": mesh has " + std::to_string(m.topology->components) + " separate parts");
  }
  m.surface_area = mp.area;
  m.bbox = Eigen::AlignedBox3d();
  for (const auto& v : mesh.vertices) m.bbox.extend(v);
  m.samples = sampleSurface(mesh, opt.sampling);
  m.cylinder = inscribedCylinder(mesh, m.center_of_mass, m.gravity);
  if (m.cylinder.radius <= 0.0) {
    m.warnings.push_back(name + ": the gravity axis through the centre of mass misses the object: inscribed cylinder is empty");
  }
  m.distance = dist;
  m.mesh = std::move(mesh);
  finish(m, opt);
  return m;
}

ObjectModel buildObjectModel(const PointCloud& raw, const std::string& name, const ObjectOptions& opt) {
  opt.validate();
  validateCloud(raw, name);
  ObjectModel m;
  m.name = name;
  m.kind = ObjectKind::PointCloud;
  m.gravity = opt.gravity.normalized();
  PointCloud cloud = raw;
  for (auto& p : cloud.points) p *= opt.scale;
  m.samples = cloudSamples(cloud, opt.normals);
  if (!raw.hasNormals()) m.warnings.push_back(name + ": no normals in the file: estimated (PCA, oriented outward)");
  double area = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.samples.size(); ++i) {
    area += m.samples.areas[i];
    c += m.samples.areas[i] * m.samples.points[i];
  }
  m.surface_area = area;
  m.center_of_mass = area > 0.0 ? Eigen::Vector3d(c / area) : m.samples.points.front();
  m.center_of_mass_method = "surface";
  m.watertight = false;
  m.bbox = Eigen::AlignedBox3d();
  for (const auto& p : m.samples.points) m.bbox.extend(p);
  m.cylinder = inscribedCylinder(m.samples.points, m.center_of_mass, m.gravity);
  finish(m, opt);
  return m;
}

bool ObjectModel::inside(const Eigen::Vector3d& p) const {
  if (!distance || !watertight) throw InputError(name + ": inside test needs a closed (watertight) mesh");
  return distance->inside(p);
}

double ObjectModel::signedDistance(const Eigen::Vector3d& p) const {
  if (!distance || !watertight) throw InputError(name + ": signed distance needs a closed (watertight) mesh");
  return distance->signedDistance(p);
}

}  // namespace graspmap::object
