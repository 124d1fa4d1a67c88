// HDF5 is included here only. The file is built in memory (the core driver without a backing
// store) and returned as bytes, so that the caller writes it all or nothing like every other
// output. Layout: docs/hdf5.md.
#include "graspmap/io/map_hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"

namespace graspmap::io {

namespace {

/// Owns one HDF5 identifier; closes it with the matching function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t), const char* what) : id_(id), close_(close) {
    if (id_ < 0) throw InputError(std::string("HDF5: cannot create ") + what);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  [[nodiscard]] hid_t get() const { return id_; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t rc, const std::string& what) {
  if (rc < 0) throw InputError("HDF5: cannot write " + what);
}

template <class T>
hid_t nativeType();
template <>
hid_t nativeType<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t nativeType<float>() { return H5T_NATIVE_FLOAT; }
template <>
hid_t nativeType<std::int8_t>() {
  return H5T_NATIVE_INT8;
}
template <>
hid_t nativeType<std::uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t nativeType<std::uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t nativeType<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t nativeType<std::int64_t>() { return H5T_NATIVE_INT64; }
template <>
hid_t nativeType<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}

/// Creation properties of every dataset: no modification times in the object headers (so that the
/// same map gives the same bytes), and for datasets of more than a few values, chunks of about
/// 64 KiB along the first dimension, shuffled and deflated.
template <class T>
Handle datasetProperties(const std::vector<hsize_t>& dims, hsize_t n, const char* name) {
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, name);
  check(H5Pset_obj_track_times(dcpl.get(), 0), name);
  if (n >= 64 && !dims.empty()) {
    std::vector<hsize_t> chunk(dims);
    const hsize_t row = n / dims[0];  // values per first-dimension index
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], (hsize_t{1} << 16) / (sizeof(T) * row)));
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), name);
    check(H5Pset_shuffle(dcpl.get()), name);
    check(H5Pset_deflate(dcpl.get(), 6), name);
  }
  return dcpl;
}

/// A variable-length UTF-8 string attribute (h5py reads it as str).
void textAttribute(hid_t obj, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), name);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, name.c_str());
  Handle attr(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name.c_str());
  const char* v = value.c_str();
  check(H5Awrite(attr.get(), type.get(), &v), name);
}

/// A dataset of `dims` (row-major) from `data`, with its `units` attribute; an empty dataset when a
/// dimension is 0.
template <class T>
void dataset(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const std::vector<T>& data,
             const char* units) {
  hsize_t n = 1;
  for (auto d : dims) n *= d;
  if (n != data.size()) throw std::logic_error(std::string("HDF5 dataset ") + name + ": size mismatch");
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, name);
  const Handle dcpl = datasetProperties<T>(dims, n, name);
  Handle set(H5Dcreate2(parent, name, nativeType<T>(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose,
             name);
  if (n > 0) check(H5Dwrite(set.get(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
  textAttribute(set.get(), "units", units);
}

/// A scalar (rank 0) float64 dataset, as ACRONYM's `object/scale` and `object/mass`: h5py reads
/// `f[name][()]` as a float.
void scalarDataset(hid_t parent, const char* name, double v, const char* units) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, name);
  const Handle dcpl = datasetProperties<double>({}, 1, name);
  Handle set(H5Dcreate2(parent, name, H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose,
             name);
  check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v), name);
  textAttribute(set.get(), "units", units);
}

/// A scalar variable-length UTF-8 string dataset, as ACRONYM's `object/file`: h5py reads
/// `f[name][()]` as bytes (`.decode("utf-8")` gives the text).
void textDataset(hid_t parent, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), name);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), name);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, name);
  const Handle dcpl = datasetProperties<char>({}, 1, name);
  Handle set(H5Dcreate2(parent, name, type.get(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose, name);
  const char* v = value.c_str();
  check(H5Dwrite(set.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &v), name);
}

void vec3(hid_t parent, const char* name, const Eigen::Vector3d& v, const char* units) {
  dataset<double>(parent, name, {3}, {v.x(), v.y(), v.z()}, units);
}

template <class T>
void numberAttribute(hid_t obj, const char* name, const std::vector<T>& values) {
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, name);
  Handle attr(H5Acreate2(obj, name, nativeType<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name);
  check(H5Awrite(attr.get(), nativeType<T>(), values.data()), name);
}

/// A group without modification times (deterministic bytes).
Handle group(hid_t parent, const char* name) {
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, name);
  check(H5Pset_obj_track_times(gcpl.get(), 0), name);
  return Handle(H5Gcreate2(parent, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose, name);
}

void writeRootAttributes(hid_t root, const map::GraspMap& m) {
  textAttribute(root, "format", "graspmap-hdf5");
  numberAttribute<std::uint32_t>(root, "format_version", {kHdf5FormatVersion});
  numberAttribute<std::uint32_t>(root, "map_format_version", {map::kFormatVersion});
  textAttribute(root, "units",
                "lengths m, angles rad, areas m^2, epsilon dimensionless (torques divided by torque_scale)");
  textAttribute(root, "frames",
                "every position and transform is in the object frame (the mesh file's frame, scaled); "
                "grasps/transforms maps hand-frame coordinates to object-frame coordinates");
  numberAttribute<double>(root, "sigma", {m.sigma});
  numberAttribute<double>(root, "origin", {m.origin.x(), m.origin.y(), m.origin.z()});
  numberAttribute<std::int32_t>(root, "grid", {m.dims.nx, m.dims.ny, m.dims.nz});
  numberAttribute<double>(root, "zone_radii", {m.zone_inscribed, m.zone_circumscribed});
  std::string fingers;
  for (std::size_t f = 0; f < m.fingers.size(); ++f) fingers += (f ? "," : "") + m.fingers[f];
  textAttribute(root, "fingers", fingers);
  numberAttribute<std::uint32_t>(root, "finger_dofs", m.finger_dofs);
  Handle prov = group(root, "provenance");
  for (const auto& [k, v] : m.provenance) textAttribute(prov.get(), k, v);
}

void writeGrasps(hid_t g, const map::GraspMap& m) {
  const std::size_t N = m.poses.size(), F = m.fingers.size(), D = m.totalDofs();
  std::vector<double> transforms(N * 16), epsilon(N), tcp(N * 3);
  std::vector<std::uint32_t> s_ricr(N * F), contacts(N * F), s_ricr_total(N);
  std::vector<float> ricr_area(N * F), q_goal(N * D);
  std::vector<double> contact_points(N * F * 3);
  std::vector<std::int32_t> voxel(N * 3);
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    const auto ijk = m.dims.ijk(v);
    for (std::uint64_t i = m.voxel_first[v]; i < m.voxel_first[v] + m.voxel_count[v]; ++i) {
      for (int k = 0; k < 3; ++k) voxel[3 * i + static_cast<std::size_t>(k)] = ijk[static_cast<std::size_t>(k)];
    }
  }
  for (std::size_t i = 0; i < N; ++i) {
    const auto& p = m.poses[i];
    const Eigen::Matrix3d R = p.orientation.cast<double>().toRotationMatrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        transforms[16 * i + 4 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)] = R(r, c);
      transforms[16 * i + 4 * static_cast<std::size_t>(r) + 3] = p.position[r];
    }
    transforms[16 * i + 15] = 1.0;
    epsilon[i] = p.epsilon;
    const Eigen::Vector3d t = m.poseTcp(i);
    for (int k = 0; k < 3; ++k) tcp[3 * i + static_cast<std::size_t>(k)] = t[k];
    for (std::size_t f = 0; f < F; ++f) {
      s_ricr[F * i + f] = p.ricr_samples[f];
      s_ricr_total[i] += p.ricr_samples[f];
      ricr_area[F * i + f] = p.ricr_area[f];
      contacts[F * i + f] = p.contacts[f];
      for (int k = 0; k < 3; ++k)
        contact_points[3 * (F * i + f) + static_cast<std::size_t>(k)] = m.object.sample_points[p.contacts[f]][k];
    }
    for (std::size_t d = 0; d < D; ++d) q_goal[D * i + d] = p.q_goal[d];
  }
  dataset(g, "transforms", {N, 4, 4}, transforms, "m (translation column); rotation dimensionless");
  dataset(g, "tcp", {N, 3}, tcp, "m");
  dataset(g, "epsilon", {N}, epsilon, "1 (Ferrari-Canny L1, torques divided by object/torque_scale)");
  dataset(g, "s_ricr", {N, F}, s_ricr, "region surface samples, per finger");
  dataset(g, "s_ricr_total", {N}, s_ricr_total, "region surface samples, all fingers");
  dataset(g, "ricr_area", {N, F}, ricr_area, "m^2");
  dataset(g, "q_goal", {N, D}, q_goal, "rad");
  dataset(g, "contacts", {N, F}, contacts, "index into object/sample_points");
  dataset(g, "contact_points", {N, F, 3}, contact_points, "m");
  dataset(g, "voxel", {N, 3}, voxel, "voxel index (i, j, k)");
  // The region points (format 3): grasp i's regions are region_samples[region_first[i] ..],
  // finger after finger (s_ricr each), indices into object/region_points.
  std::vector<std::uint64_t> region_first(N);
  std::vector<std::uint32_t> region_samples;
  for (std::size_t i = 0; i < N; ++i) {
    region_first[i] = region_samples.size();
    region_samples.insert(region_samples.end(), m.poses[i].region.begin(), m.poses[i].region.end());
  }
  dataset(g, "region_first", {N}, region_first, "index into grasps/region_samples");
  dataset(g, "region_samples", {region_samples.size()}, region_samples, "index into object/region_points");
}

/// `grasps/qualities`: graspmap's epsilon always; with physics results also ACRONYM's success field
/// `flex/object_in_gripper` (1 = checked and held at the chosen friction, 0 = failed, not checkable or
/// not checked) and graspmap's own per-friction outcome.
void writeQualities(hid_t grasps, const map::GraspMap& m, const Hdf5Labels& labels) {
  const std::size_t N = m.poses.size();
  Handle q = group(grasps, "qualities");
  {
    Handle own = group(q.get(), "graspmap");
    std::vector<double> epsilon(N);
    for (std::size_t i = 0; i < N; ++i) epsilon[i] = m.poses[i].epsilon;
    dataset(own.get(), "epsilon", {N}, epsilon, "1 (as grasps/epsilon)");
    if (labels.physics) {
      const map::PhysicsResults& r = *labels.physics;
      const std::size_t M = r.mu.size();
      std::vector<std::int8_t> outcome(N * M, -1);
      std::vector<std::uint8_t> failure(N * M, 0);
      std::vector<float> worst(N * M, std::numeric_limits<float>::quiet_NaN());
      std::vector<float> robustness(N * M, -1.0f);
      bool robust = false;
      for (std::size_t k = 0; k < M; ++k) {
        for (const map::PhysicsPoseResult& p : r.results[k]) {
          outcome[M * p.pose + k] = p.pass ? 1 : 0;
          failure[M * p.pose + k] = p.failure;
          if (p.simulated) worst[M * p.pose + k] = p.worstDisplacement();
          if (p.robustness_trials > 0) robustness[M * p.pose + k] = static_cast<float>(p.robustness());
          robust = robust || p.robustness_trials > 0;
        }
      }
      dataset(own.get(), "physics_mu", {M}, r.mu, "1 (Coulomb friction of each physics column)");
      dataset(own.get(), "physics_pass", {N, M}, outcome, "1 held, 0 failed, -1 not checked");
      dataset(own.get(), "physics_failure", {N, M}, failure, "failure code (docs/physics.md), 0 none");
      dataset(own.get(), "physics_worst_displacement", {N, M}, worst, "m (NaN: not simulated)");
      if (robust) {
        dataset(own.get(), "physics_robustness", {N, M}, robustness,
                "1: fraction of the perturbed executions that held (-1: not measured)");
      }
    }
  }
  if (!labels.physics) return;
  const map::PhysicsResults& r = *labels.physics;
  std::vector<std::int8_t> success(N, 0);
  for (const map::PhysicsPoseResult& p : r.results.at(labels.mu_index)) success[p.pose] = p.pass ? 1 : 0;
  Handle flex = group(q.get(), "flex");
  dataset(flex.get(), "object_in_gripper", {N}, success,
          "1 held in graspmap's MuJoCo check (not FleX) at grasps/qualities/graspmap/physics_mu[mu_index], "
          "0 failed or not checked");
  Handle set(H5Dopen2(flex.get(), "object_in_gripper", H5P_DEFAULT), H5Dclose, "object_in_gripper");
  numberAttribute<std::uint32_t>(set.get(), "mu_index", {static_cast<std::uint32_t>(labels.mu_index)});
  numberAttribute<double>(set.get(), "mu", {r.mu[labels.mu_index]});
  numberAttribute<std::uint64_t>(set.get(), "checked", {r.results[labels.mu_index].size()});
}

void writeVoxels(hid_t g, const map::GraspMap& m) {
  const std::vector<hsize_t> grid{static_cast<hsize_t>(m.dims.nx), static_cast<hsize_t>(m.dims.ny),
                                  static_cast<hsize_t>(m.dims.nz)};
  // The map stores voxels with x fastest; the datasets are [i][j][k], so transpose.
  const std::size_t V = m.dims.size();
  std::vector<std::int64_t> nearest(V), first(V);
  std::vector<std::uint32_t> count(V);
  std::vector<double> dist(V);
  for (std::size_t v = 0; v < V; ++v) {
    const auto ijk = m.dims.ijk(v);
    const std::size_t o = (static_cast<std::size_t>(ijk[0]) * grid[1] + static_cast<std::size_t>(ijk[1])) * grid[2] +
                          static_cast<std::size_t>(ijk[2]);
    nearest[o] = m.nearest[v];
    dist[o] = m.nearest_distance[v];
    first[o] = static_cast<std::int64_t>(m.voxel_first[v]);
    count[o] = m.voxel_count[v];
  }
  dataset(g, "nearest", grid, nearest, "flat voxel index i + nx (j + ny k), -1 none");
  dataset(g, "nearest_distance", grid, dist, "m");
  dataset(g, "first_grasp", grid, first, "index into grasps");
  dataset(g, "grasp_count", grid, count, "grasps");
}

void points(hid_t g, const char* name, const std::vector<Eigen::Vector3f>& p, const char* units) {
  std::vector<float> flat;
  flat.reserve(3 * p.size());
  for (const auto& x : p) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  dataset(g, name, {p.size(), 3}, flat, units);
}

void writeObject(hid_t g, const map::GraspMap& m, const Hdf5Labels& labels) {
  const auto& o = m.object;
  // ACRONYM's object fields: file (the mesh's name), scale, and where known mass, density, friction.
  textDataset(g, "file", m.provenanceValue("object.file"));
  const std::string scale = m.provenanceValue("object.scale");
  scalarDataset(g, "scale", scale.empty() ? 1.0 : std::stod(scale), "1 (mesh units to m)");
  const std::string mu = m.provenanceValue("generate.mu");
  if (labels.physics) {
    scalarDataset(g, "friction", labels.physics->mu.at(labels.mu_index), "1 (of grasps/qualities/flex)");
  } else if (!mu.empty()) {
    scalarDataset(g, "friction", std::stod(mu), "1 (the grasp analysis' friction, generate.mu)");
  }
  if (labels.physics) {
    for (const auto& [k, v] : labels.physics->settings) {
      if (k == "physics.density") scalarDataset(g, "density", std::stod(v), "kg/m^3");
      if (k == "object.mass") scalarDataset(g, "mass", std::stod(v), "kg");
    }
  }
  vec3(g, "center_of_mass", o.center_of_mass, "m");
  check(H5Lcreate_hard(g, "center_of_mass", g, "com", H5P_DEFAULT, H5P_DEFAULT), "object/com");  // ACRONYM's name
  vec3(g, "gravity", o.gravity, "1 (unit vector)");
  vec3(g, "bbox_min", o.bbox_min, "m");
  vec3(g, "bbox_max", o.bbox_max, "m");
  dataset<double>(g, "inscribed_cylinder", {3}, {o.cylinder_radius, o.cylinder_h_top, o.cylinder_h_bottom}, "m");
  dataset<double>(g, "torque_scale", {1}, {o.torque_scale}, "m");
  points(g, "sample_points", o.sample_points, "m");
  points(g, "sample_normals", o.sample_normals, "1 (unit outward normals)");
  points(g, "region_points", o.region_points, "m");
  points(g, "region_normals", o.region_normals, "1 (unit outward normals)");
}

void writeHand(hid_t g, const map::GraspMap& m) {
  textAttribute(g, "name", m.hand.name);
  vec3(g, "tcp", m.hand.tcp, "m (hand frame)");
  std::vector<float> spheres;
  for (const auto& s : m.hand.proxy_spheres)
    for (int k = 0; k < 4; ++k) spheres.push_back(s[k]);
  dataset(g, "proxy_spheres", {m.hand.proxy_spheres.size(), 4}, spheres, "m (x, y, z, radius; hand frame)");
}

}  // namespace

std::string mapHdf5(const map::GraspMap& m, const Hdf5Labels& labels) {
  if (labels.physics) {
    if (labels.physics->map_poses != m.poses.size()) throw std::logic_error("mapHdf5: physics results of another map");
    if (labels.mu_index >= labels.physics->mu.size()) throw std::logic_error("mapHdf5: mu_index out of range");
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as return codes, not on stderr
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access list");
  check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0), "the in-memory file driver");
  std::string bytes;
  {
    Handle file(H5Fcreate("graspmap-in-memory.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, "the file");
    const hid_t root = file.get();
    writeRootAttributes(root, m);
    {
      Handle g = group(root, "grasps");
      writeGrasps(g.get(), m);
      writeQualities(g.get(), m, labels);
    }
    writeVoxels(group(root, "voxels").get(), m);
    writeObject(group(root, "object").get(), m, labels);
    writeHand(group(root, "hand").get(), m);
    check(H5Fflush(root, H5F_SCOPE_GLOBAL), "the file");
    const ssize_t size = H5Fget_file_image(root, nullptr, 0);
    if (size <= 0) throw InputError("HDF5: cannot read back the in-memory file");
    bytes.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(root, bytes.data(), bytes.size()) != size) throw InputError("HDF5: cannot read back the in-memory file");
  }
  return bytes;
}

}  // namespace graspmap::io
