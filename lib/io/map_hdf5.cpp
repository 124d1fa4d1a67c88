// HDF5 is included here only. The file is built in memory (the core driver without a backing
// store) and returned as bytes, so that the caller writes it all or nothing like every other
// output. Layout: docs/hdf5.md.
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/io/map_hdf5.hpp"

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
hid_t nativeType<std::uint32_t>() { return H5T_NATIVE_UINT32; }
template <>
hid_t nativeType<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t nativeType<std::int64_t>() { return H5T_NATIVE_INT64; }
template <>
hid_t nativeType<std::uint64_t>() {
  return H5T_NATIVE_UINT64;
}

/// A dataset of `dims` (row-major) from `data`; an empty dataset when a dimension is 0.
template <class T>
void dataset(hid_t parent, const char* name, const std::vector<hsize_t>& dims, const std::vector<T>& data) {
  hsize_t n = 1;
  for (auto d : dims) n *= d;
  if (n != data.size()) throw std::logic_error(std::string("HDF5 dataset ") + name + ": size mismatch");
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, name);
  Handle set(H5Dcreate2(parent, name, nativeType<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose, name);
  if (n > 0) check(H5Dwrite(set.get(), nativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
}

void vec3(hid_t parent, const char* name, const Eigen::Vector3d& v) { dataset<double>(parent, name, {3}, {v.x(), v.y(), v.z()}); }

void scalar(hid_t parent, const char* name, double v) { dataset<double>(parent, name, {1}, {v}); }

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

template <class T>
void numberAttribute(hid_t obj, const char* name, const std::vector<T>& values) {
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, name);
  Handle attr(H5Acreate2(obj, name, nativeType<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, name);
  check(H5Awrite(attr.get(), nativeType<T>(), values.data()), name);
}

}  // namespace

std::string mapHdf5(const map::GraspMap& m) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as return codes, not on stderr
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access list");
  check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, 0), "the in-memory file driver");
  std::string bytes;
  {
    Handle file(H5Fcreate("graspmap-in-memory.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose, "the file");
    const hid_t root = file.get();
    textAttribute(root, "format", "graspmap-hdf5");
    numberAttribute<std::uint32_t>(root, "format_version", {1});
    numberAttribute<std::uint32_t>(root, "map_format_version", {map::kFormatVersion});
    textAttribute(root, "units", "lengths m, angles rad, areas m^2, epsilon dimensionless (torques divided by torque_scale)");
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
    {
      Handle prov(H5Gcreate2(root, "provenance", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "provenance");
      for (const auto& [k, v] : m.provenance) textAttribute(prov.get(), k, v);
    }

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
        for (int c = 0; c < 3; ++c) transforms[16 * i + 4 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)] = R(r, c);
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
        for (int k = 0; k < 3; ++k) contact_points[3 * (F * i + f) + static_cast<std::size_t>(k)] = m.object.sample_points[p.contacts[f]][k];
      }
      for (std::size_t d = 0; d < D; ++d) q_goal[D * i + d] = p.q_goal[d];
    }
    {
      Handle g(H5Gcreate2(root, "grasps", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "grasps");
      dataset(g.get(), "transforms", {N, 4, 4}, transforms);
      dataset(g.get(), "tcp", {N, 3}, tcp);
      dataset(g.get(), "epsilon", {N}, epsilon);
      dataset(g.get(), "s_ricr", {N}, s_ricr_total);
      dataset(g.get(), "s_ricr_per_finger", {N, F}, s_ricr);
      dataset(g.get(), "ricr_area", {N, F}, ricr_area);
      dataset(g.get(), "q_goal", {N, D}, q_goal);
      dataset(g.get(), "contacts", {N, F}, contacts);
      dataset(g.get(), "contact_points", {N, F, 3}, contact_points);
      dataset(g.get(), "voxel", {N, 3}, voxel);
      // The region points (format 3): grasp i's regions are region_samples[region_first[i] ..],
      // finger after finger (s_ricr_per_finger each), indices into object/region_points.
      std::vector<std::uint64_t> region_first(N);
      std::vector<std::uint32_t> region_samples;
      for (std::size_t i = 0; i < N; ++i) {
        region_first[i] = region_samples.size();
        region_samples.insert(region_samples.end(), m.poses[i].region.begin(), m.poses[i].region.end());
      }
      dataset(g.get(), "region_first", {N}, region_first);
      dataset(g.get(), "region_samples", {region_samples.size()}, region_samples);
    }
    {
      Handle g(H5Gcreate2(root, "voxels", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "voxels");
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
      dataset(g.get(), "nearest", grid, nearest);
      dataset(g.get(), "nearest_distance", grid, dist);
      dataset(g.get(), "first_grasp", grid, first);
      dataset(g.get(), "grasp_count", grid, count);
    }
    {
      Handle g(H5Gcreate2(root, "object", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "object");
      const auto& o = m.object;
      vec3(g.get(), "center_of_mass", o.center_of_mass);
      vec3(g.get(), "gravity", o.gravity);
      vec3(g.get(), "bbox_min", o.bbox_min);
      vec3(g.get(), "bbox_max", o.bbox_max);
      dataset<double>(g.get(), "inscribed_cylinder", {3}, {o.cylinder_radius, o.cylinder_h_top, o.cylinder_h_bottom});
      scalar(g.get(), "torque_scale", o.torque_scale);
      std::vector<float> pts, nrm;
      for (std::size_t s = 0; s < o.sample_points.size(); ++s)
        for (int k = 0; k < 3; ++k) {
          pts.push_back(o.sample_points[s][k]);
          nrm.push_back(o.sample_normals[s][k]);
        }
      dataset(g.get(), "sample_points", {o.sample_points.size(), 3}, pts);
      dataset(g.get(), "sample_normals", {o.sample_normals.size(), 3}, nrm);
      std::vector<float> rpts, rnrm;
      for (std::size_t s = 0; s < o.region_points.size(); ++s)
        for (int k = 0; k < 3; ++k) {
          rpts.push_back(o.region_points[s][k]);
          rnrm.push_back(o.region_normals[s][k]);
        }
      dataset(g.get(), "region_points", {o.region_points.size(), 3}, rpts);
      dataset(g.get(), "region_normals", {o.region_normals.size(), 3}, rnrm);
    }
    {
      Handle g(H5Gcreate2(root, "hand", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose, "hand");
      textAttribute(g.get(), "name", m.hand.name);
      vec3(g.get(), "tcp", m.hand.tcp);
      std::vector<float> spheres;
      for (const auto& s : m.hand.proxy_spheres)
        for (int k = 0; k < 4; ++k) spheres.push_back(s[k]);
      dataset(g.get(), "proxy_spheres", {m.hand.proxy_spheres.size(), 4}, spheres);
    }
    check(H5Fflush(root, H5F_SCOPE_GLOBAL), "the file");
    const ssize_t size = H5Fget_file_image(root, nullptr, 0);
    if (size <= 0) throw InputError("HDF5: cannot read back the in-memory file");
    bytes.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(root, bytes.data(), bytes.size()) != size) throw InputError("HDF5: cannot read back the in-memory file");
  }
  return bytes;
}

}  // namespace graspmap::io
