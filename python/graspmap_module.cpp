/// Python bindings (docs/python.md): the map reader and the virtual fixture, with numpy arrays.
/// Links the light libraries only (graspmap::fixture -> graspmap::map -> graspmap::core; checked in
/// python/CMakeLists.txt), so `import graspmap` loads neither PCL nor CGAL nor any other heavy
/// dependency. Frames and units are those of the C++ API: object frame of the map, metres,
/// seconds, radians. Quaternions cross the boundary as (w, x, y, z).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/fixture/fixture.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/version.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace graspmap::python {

void bindPhysics(py::module_& m);  // graspmap_physics.cpp

namespace {

// ---- numpy helpers ---------------------------------------------------------------------------------

/// A read-only numpy array that owns `data` (moved into a capsule; no reference to any C++ object,
/// so cached arrays never form reference cycles with their Map). `fortran`: first index fastest
/// (the map's voxel order: [i, j, k] with i fastest, so flat index i + nx (j + ny k)).
template <class T>
py::array_t<T> owned(std::vector<T>&& data, const std::vector<py::ssize_t>& shape, bool fortran = false) {
  auto* held = new std::vector<T>(std::move(data));
  py::capsule owner(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = sizeof(T);
  if (fortran) {
    for (std::size_t d = 0; d < shape.size(); ++d) {
      strides[d] = step;
      step *= shape[d];
    }
  } else {
    for (std::size_t d = shape.size(); d-- > 0;) {
      strides[d] = step;
      step *= shape[d];
    }
  }
  py::array_t<T> a(shape, strides, held->data(), owner);
  a.attr("setflags")("write"_a = false);
  return a;
}

py::array_t<double> vec(const Eigen::VectorXd& v) {
  return owned(std::vector<double>(v.data(), v.data() + v.size()), {static_cast<py::ssize_t>(v.size())});
}

/// (w, x, y, z), the order used everywhere at the Python boundary (Eigen stores x, y, z, w).
py::array_t<double> wxyz(const Eigen::Quaterniond& q) {
  return vec(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
}

std::string text(const Eigen::VectorXd& v) {
  std::ostringstream s;
  s << '(';
  for (Eigen::Index i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << ')';
  return s.str();
}

/// The shortest text that reads back as d (Python's float repr: 0.1, 1e-05, inf, nan).
std::string num(double d) {
  if (std::isnan(d)) return "nan";
  if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
  std::array<char, 32> b{};
  const auto r = std::to_chars(b.data(), b.data() + b.size(), d);
  std::string s(b.data(), r.ptr);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

/// (x, y, z) with num's round-trip values, for the reprs.
std::string tup(const Eigen::VectorXd& v) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) s += ", ";
    s += num(v[i]);
  }
  s += ')';
  return s;
}

/// A Python str literal of s ('name'), for the reprs.
std::string quoted(const std::string& s) {
  return py::repr(py::str(s)).cast<std::string>();
}

/// A quaternion given as (w, x, y, z), normalised; zero or non-finite input is refused naming the argument.
Eigen::Quaterniond quat(const Eigen::Vector4d& q, const char* name) {
  const double n = q.norm();
  if (!std::isfinite(n) || n == 0.0) {
    throw py::value_error(std::string(name) + " = " + text(q) + ": must be a finite, non-zero quaternion (w, x, y, z)");
  }
  return Eigen::Quaterniond(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
}

// ---- Map -------------------------------------------------------------------------------------------

/// A loaded map plus numpy arrays of its pose records and voxel tables, each built (copied) on first
/// use and cached. The GraspMap lives in the C++ instance the Python object holds: its address is
/// stable, which TargetSelector relies on (it keeps a reference; keep_alive holds the Map).
class Map {
 public:
  Map(map::GraspMap m, std::string source) : m_(std::move(m)), source_(std::move(source)) {}

  static std::unique_ptr<Map> load(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec) && !ec) {
      errno = ENOENT;
      PyErr_SetFromErrnoWithFilenameObject(PyExc_FileNotFoundError, py::str(path.string()).ptr());
      throw py::error_already_set();
    }
    return std::make_unique<Map>(map::loadMap(path.string()), path.string());
  }

  [[nodiscard]] const map::GraspMap& data() const { return m_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] py::ssize_t size() const { return static_cast<py::ssize_t>(m_.poses.size()); }
  [[nodiscard]] py::ssize_t fingerCount() const { return static_cast<py::ssize_t>(m_.fingers.size()); }

  /// The array `name`, built by `make` on first use.
  py::object cached(const std::string& name, const std::function<py::object()>& make) {
    auto it = cache_.find(name);
    if (it == cache_.end()) it = cache_.emplace(name, make()).first;
    return it->second;
  }

  /// Per pose, `width` values of type T written by `fill(pose, out)`: shape (N, width), or (N,) for width -1
  /// (one value).
  template <class T, class Fill>
  py::object perPose(const std::string& name, py::ssize_t width, Fill fill) {
    return cached(name, [&] {
      const py::ssize_t n = size(), w = width < 0 ? 1 : width;
      std::vector<T> out(static_cast<std::size_t>(n * w));
      for (py::ssize_t i = 0; i < n; ++i) fill(static_cast<std::size_t>(i), out.data() + i * w);
      return py::object(width < 0 ? owned(std::move(out), {n}) : owned(std::move(out), {n, width}));
    });
  }

  /// Per voxel, [i, j, k] over the grid (first index fastest, as stored).
  template <class T, class Src>
  py::object perVoxel(const std::string& name, const std::vector<Src>& src) {
    return cached(name, [&] {
      std::vector<T> out(src.begin(), src.end());
      return py::object(owned(std::move(out), {m_.dims.nx, m_.dims.ny, m_.dims.nz}, true));
    });
  }

  /// The voxel (i, j, k) containing p: floor((p - origin) / sigma); the grid covers the half-open box
  /// [origin, origin + sigma (nx, ny, nz)). Raises ValueError outside it.
  [[nodiscard]] std::array<std::int32_t, 3> voxelOf(const Eigen::Vector3d& p, const std::string& what = "point") const {
    const Eigen::Vector3d g = (p - m_.origin) / m_.sigma;
    const std::array<std::int32_t, 3> n{m_.dims.nx, m_.dims.ny, m_.dims.nz};
    std::array<std::int32_t, 3> ijk{};
    for (int a = 0; a < 3; ++a) {
      const double f = std::floor(g[a]);
      if (!(f >= 0.0 && f < n[static_cast<std::size_t>(a)])) {  // also NaN
        const Eigen::Vector3d hi = m_.origin + m_.sigma * Eigen::Vector3d(n[0], n[1], n[2]);
        throw py::value_error(what + " " + text(p) + " is outside the map's grid [" + text(m_.origin) + ", " +
                              text(hi) + ")");
      }
      ijk[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(f);
    }
    return ijk;
  }

  /// (i, j, k) of the valid voxel nearest to the voxel containing p (the nearest table), (-1, -1, -1)
  /// when the map has none. ValueError outside the grid, as voxelOf.
  [[nodiscard]] std::array<std::int32_t, 3> nearestValid(const Eigen::Vector3d& p,
                                                         const std::string& what = "point") const {
    const auto ijk = voxelOf(p, what);
    const std::int64_t n = m_.nearest[m_.dims.index(ijk[0], ijk[1], ijk[2])];
    if (n < 0) return {-1, -1, -1};
    return m_.dims.ijk(static_cast<std::size_t>(n));
  }

  [[nodiscard]] std::size_t checkedIndex(std::int64_t i, std::int64_t j, std::int64_t k) const {
    if (i < 0 || j < 0 || k < 0 || i >= m_.dims.nx || j >= m_.dims.ny || k >= m_.dims.nz) {
      throw py::index_error("voxel (" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
                            ") is outside the grid (" + std::to_string(m_.dims.nx) + ", " + std::to_string(m_.dims.ny) +
                            ", " + std::to_string(m_.dims.nz) + ")");
    }
    return m_.dims.index(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), static_cast<std::int32_t>(k));
  }

 private:
  map::GraspMap m_;
  std::string source_;
  std::map<std::string, py::object> cache_;
};

py::tuple ijkTuple(const std::array<std::int32_t, 3>& a) {
  return py::make_tuple(a[0], a[1], a[2]);
}

/// A voxel query of one point or many: p of shape (3,) gives query(p) as an (i, j, k) tuple (None for
/// (-1, -1, -1)); shape (N, 3) gives an (N, 3) int32 array of query(p[n]) rows (-1 rows kept). Any
/// other shape is a ValueError naming it.
template <class Query>
py::object pointQuery(const py::array_t<double, py::array::forcecast>& p, Query query) {
  if (p.ndim() == 1 && p.shape(0) == 3) {
    const auto a = p.unchecked<1>();
    const auto ijk = query(Eigen::Vector3d(a(0), a(1), a(2)), "point");
    if (ijk[0] < 0) return py::none();
    return ijkTuple(ijk);
  }
  if (p.ndim() != 2 || p.shape(1) != 3) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < p.ndim(); ++d) {
      if (d) shape += ", ";
      shape += std::to_string(p.shape(d));
    }
    throw py::value_error("p must have shape (3,) or (N, 3), not " + shape + (p.ndim() == 1 ? ",)" : ")"));
  }
  const auto a = p.unchecked<2>();
  std::vector<std::int32_t> out(static_cast<std::size_t>(3 * a.shape(0)));
  for (py::ssize_t n = 0; n < a.shape(0); ++n) {
    std::string what = "points[";
    what += std::to_string(n);
    what += ']';
    const auto ijk = query(Eigen::Vector3d(a(n, 0), a(n, 1), a(n, 2)), what);
    std::copy(ijk.begin(), ijk.end(), out.begin() + 3 * n);
  }
  return owned(std::move(out), {a.shape(0), 3});
}

void bindMap(py::module_& m) {
  py::class_<map::ObjectRecord>(m, "ObjectRecord",
                                "The object as the map stores it (object frame, m). Obtained from Map.object.")
      .def_property_readonly("center_of_mass", [](const map::ObjectRecord& o) { return vec(o.center_of_mass); })
      .def_property_readonly("gravity", [](const map::ObjectRecord& o) { return vec(o.gravity); })
      .def_property_readonly("bbox_min", [](const map::ObjectRecord& o) { return vec(o.bbox_min); })
      .def_property_readonly("bbox_max", [](const map::ObjectRecord& o) { return vec(o.bbox_max); })
      .def_property_readonly(
          "cylinder",
          [](const map::ObjectRecord& o) {
            return py::make_tuple(o.cylinder_radius, o.cylinder_h_top, o.cylinder_h_bottom);
          },
          "Inscribed cylinder (r, h_top, h_bottom), m, along -gravity through the centre of mass.")
      .def_readonly("torque_scale", &map::ObjectRecord::torque_scale, "L, m (epsilon's torque normalisation)")
      .def_property_readonly(
          "sample_points",
          [](const map::ObjectRecord& o) {
            std::vector<float> v;
            for (const auto& p : o.sample_points) v.insert(v.end(), p.data(), p.data() + 3);
            return owned(std::move(v), {static_cast<py::ssize_t>(o.sample_points.size()), 3});
          },
          "(S, 3) float32 surface samples; Map.contacts index them.")
      .def_property_readonly(
          "sample_normals",
          [](const map::ObjectRecord& o) {
            std::vector<float> v;
            for (const auto& p : o.sample_normals) v.insert(v.end(), p.data(), p.data() + 3);
            return owned(std::move(v), {static_cast<py::ssize_t>(o.sample_normals.size()), 3});
          },
          "(S, 3) float32 outward unit normals.")
      .def_property_readonly(
          "region_points",
          [](const map::ObjectRecord& o) {
            std::vector<float> v;
            for (const auto& p : o.region_points) v.insert(v.end(), p.data(), p.data() + 3);
            return owned(std::move(v), {static_cast<py::ssize_t>(o.region_points.size()), 3});
          },
          "(R, 3) float32 the region surface (sample_points first, then the dense samples); Map.region indexes it.")
      .def("__repr__", [](const map::ObjectRecord& o) {
        return "graspmap.ObjectRecord(center_of_mass=" + tup(o.center_of_mass) +
               ", cylinder=" + tup(Eigen::Vector3d(o.cylinder_radius, o.cylinder_h_top, o.cylinder_h_bottom)) +
               ", torque_scale=" + num(o.torque_scale) + ", samples=" + std::to_string(o.sample_points.size()) +
               ", region_points=" + std::to_string(o.region_points.size()) + ")";
      });

  py::class_<map::HandRecord>(m, "HandRecord", "What the map stores of the hand. Obtained from Map.hand.")
      .def_readonly("name", &map::HandRecord::name)
      .def_property_readonly(
          "tcp", [](const map::HandRecord& h) { return vec(h.tcp); }, "(3,) tool centre point in the hand frame, m")
      .def_property_readonly(
          "proxy_spheres",
          [](const map::HandRecord& h) {
            std::vector<float> v;
            for (const auto& s : h.proxy_spheres) v.insert(v.end(), s.data(), s.data() + 4);
            return owned(std::move(v), {static_cast<py::ssize_t>(h.proxy_spheres.size()), 4});
          },
          "(K, 4) float32 x, y, z, radius of the open hand's collision proxy (hand frame, m).")
      .def("__repr__", [](const map::HandRecord& h) {
        return "graspmap.HandRecord(name=" + quoted(h.name) + ", tcp=" + tup(h.tcp) +
               ", proxy_spheres=" + std::to_string(h.proxy_spheres.size()) + ")";
      });

  py::class_<Map>(m, "Map",
                  "A graspability map (.gmap), loaded and checked by map::loadMap. Arrays are read-only numpy arrays; "
                  "N poses, F fingers, D finger joints, grid (nx, ny, nz). See docs/python.md.")
      .def(py::init(&Map::load), "path"_a,
           "Loads a .gmap file. FileNotFoundError when it does not exist; graspmap.InputError (a ValueError) with "
           "the loader's message when it is unusable.")
      .def_static(
          "from_bytes",
          [](const py::bytes& data, const std::string& source) {
            return std::make_unique<Map>(map::parseMap(std::string(data), source), source);
          },
          "data"_a, "source"_a = "<bytes>", "Parses the bytes of a .gmap file (errors name `source`).")
      .def_property_readonly("path", &Map::source, "The file it was loaded from (or from_bytes' source).")
      .def("__len__", &Map::size, "Number of poses N.")
      .def(
          "region",
          [](Map& self, py::ssize_t pose, py::ssize_t finger) {
            const auto& d = self.data();
            if (pose < 0 || static_cast<std::size_t>(pose) >= d.poses.size())
              throw InputError("region: pose " + std::to_string(pose) + " is not one of the map's " +
                               std::to_string(d.poses.size()));
            if (finger < 0 || static_cast<std::size_t>(finger) >= d.fingers.size())
              throw InputError("region: finger " + std::to_string(finger) + " is not one of the map's " +
                               std::to_string(d.fingers.size()));
            const auto& r = d.poses[static_cast<std::size_t>(pose)];
            std::size_t first = 0;
            for (py::ssize_t g = 0; g < finger; ++g) first += r.ricr_samples[static_cast<std::size_t>(g)];
            const std::size_t n = r.region.empty() ? 0 : r.ricr_samples[static_cast<std::size_t>(finger)];
            std::vector<std::uint32_t> v(r.region.begin() + static_cast<std::ptrdiff_t>(first),
                                         r.region.begin() + static_cast<std::ptrdiff_t>(first + n));
            return owned(std::move(v), {static_cast<py::ssize_t>(n)});
          },
          "pose"_a, "finger"_a,
          "(K,) uint32 the reachable ICR of one finger at one pose: indices into object.region_points "
          "(empty for a map without region points).")
      .def("__repr__",
           [](const Map& self) {
             const auto& d = self.data().dims;
             return "graspmap.Map(" + quoted(self.source()) + ", poses=" + std::to_string(self.size()) + ", grid=(" +
                    std::to_string(d.nx) + ", " + std::to_string(d.ny) + ", " + std::to_string(d.nz) +
                    "), sigma=" + num(self.data().sigma) +
                    ", valid_voxels=" + std::to_string(self.data().validVoxels()) + ")";
           })
      .def_property_readonly(
          "sigma", [](const Map& self) { return self.data().sigma; }, "Voxel edge, m.")
      .def_property_readonly(
          "origin", [](const Map& self) { return vec(self.data().origin); }, "(3,) corner of voxel (0, 0, 0), m.")
      .def_property_readonly(
          "grid",
          [](const Map& self) {
            const auto& d = self.data().dims;
            return py::make_tuple(d.nx, d.ny, d.nz);
          },
          "(nx, ny, nz)")
      .def_property_readonly("fingers", [](const Map& self) { return self.data().fingers; })
      .def_property_readonly(
          "finger_dofs",
          [](const Map& self) {
            return std::vector<int>(self.data().finger_dofs.begin(), self.data().finger_dofs.end());
          },
          "Joints per finger; q_goal's columns are the fingers' joints in `fingers` order.")
      .def_property_readonly(
          "zone_radii",
          [](const Map& self) { return py::make_tuple(self.data().zone_inscribed, self.data().zone_circumscribed); },
          "(inscribed, circumscribed) radii of the spheres of the poses' TCP box, m.")
      .def_property_readonly(
          "provenance",
          [](const Map& self) {
            py::dict d;  // insertion-ordered, as stored
            for (const auto& [k, v] : self.data().provenance) d[py::str(k)] = v;
            return d;
          },
          "A new dict of the stored provenance (hashes, tool version, generation parameters).")
      .def_property_readonly(
          "valid_voxels", [](const Map& self) { return self.data().validVoxels(); }, "Voxels with at least one pose.")
      .def_property_readonly(
          "object", [](const Map& self) -> const map::ObjectRecord& { return self.data().object; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "hand", [](const Map& self) -> const map::HandRecord& { return self.data().hand; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "positions",
          [](Map& self) {
            return self.perPose<double>("positions", 3, [&](std::size_t i, double* o) {
              for (int a = 0; a < 3; ++a) o[a] = self.data().poses[i].position[a];
            });
          },
          "(N, 3) float64 hand base (wrist) positions, object frame, m.")
      .def_property_readonly(
          "quaternions",
          [](Map& self) {
            return self.perPose<double>("quaternions", 4, [&](std::size_t i, double* o) {
              const auto& q = self.data().poses[i].orientation;
              o[0] = q.w(), o[1] = q.x(), o[2] = q.y(), o[3] = q.z();
            });
          },
          "(N, 4) float64 hand orientations (w, x, y, z), w >= 0: hand frame -> object frame.")
      .def_property_readonly(
          "epsilon",
          [](Map& self) {
            return self.perPose<float>("epsilon", -1,
                                       [&](std::size_t i, float* o) { *o = self.data().poses[i].epsilon; });
          },
          "(N,) float32 Ferrari-Canny epsilon (L1) of each pose's grasp.")
      .def_property_readonly(
          "s_ricr",
          [](Map& self) {
            return self.perPose<std::uint32_t>("s_ricr", self.fingerCount(), [&](std::size_t i, std::uint32_t* o) {
              for (std::size_t f = 0; f < self.data().fingers.size(); ++f) o[f] = self.data().poses[i].ricr_samples[f];
            });
          },
          "(N, F) uint32 reachable independent contact region sizes (samples) per finger.")
      .def_property_readonly(
          "ricr_area",
          [](Map& self) {
            return self.perPose<float>("ricr_area", self.fingerCount(), [&](std::size_t i, float* o) {
              for (std::size_t f = 0; f < self.data().fingers.size(); ++f) o[f] = self.data().poses[i].ricr_area[f];
            });
          },
          "(N, F) float32 region areas per finger, m^2.")
      .def_property_readonly(
          "q_goal",
          [](Map& self) {
            const auto D = static_cast<py::ssize_t>(self.data().totalDofs());
            return self.perPose<float>("q_goal", D, [&](std::size_t i, float* o) {
              const auto& q = self.data().poses[i].q_goal;
              std::copy(q.begin(), q.end(), o);
            });
          },
          "(N, D) float32 finger joints at the grasp, rad.")
      .def_property_readonly(
          "contacts",
          [](Map& self) {
            return self.perPose<std::uint32_t>("contacts", self.fingerCount(), [&](std::size_t i, std::uint32_t* o) {
              for (std::size_t f = 0; f < self.data().fingers.size(); ++f) o[f] = self.data().poses[i].contacts[f];
            });
          },
          "(N, F) uint32 per finger: index of the contact in object.sample_points.")
      .def_property_readonly(
          "voxel",
          [](Map& self) {
            return self.cached("voxel", [&] {
              const auto& d = self.data();
              std::vector<std::int32_t> out(d.poses.size() * 3);
              for (std::size_t v = 0; v < d.dims.size(); ++v) {
                const auto ijk = d.dims.ijk(v);
                for (std::size_t p = d.voxel_first[v]; p < d.voxel_first[v] + d.voxel_count[v]; ++p)
                  std::copy(ijk.begin(), ijk.end(), out.begin() + static_cast<std::ptrdiff_t>(3 * p));
              }
              return py::object(owned(std::move(out), {self.size(), 3}));
            });
          },
          "(N, 3) int32 each pose's voxel (i, j, k).")
      .def_property_readonly(
          "tcp",
          [](Map& self) {
            return self.perPose<double>("tcp", 3, [&](std::size_t i, double* o) {
              const Eigen::Vector3d t = self.data().poseTcp(i);
              for (int a = 0; a < 3; ++a) o[a] = t[a];
            });
          },
          "(N, 3) float64 each pose's TCP in the object frame (GraspMap::poseTcp: position + R hand.tcp), m.")
      .def_property_readonly(
          "nearest", [](Map& self) { return self.perVoxel<std::int64_t>("nearest", self.data().nearest); },
          "(nx, ny, nz) int64 nearest valid voxel as a flat index i + nx (j + ny k), -1 when the map has none "
          "(np.unravel_index(flat, grid, order='F') gives (i, j, k)).")
      .def_property_readonly(
          "nearest_distance",
          [](Map& self) { return self.perVoxel<double>("nearest_distance", self.data().nearest_distance); },
          "(nx, ny, nz) float64 distance between the voxel's and its nearest valid voxel's centres, m (-1: none).")
      .def_property_readonly(
          "voxel_count", [](Map& self) { return self.perVoxel<std::uint32_t>("voxel_count", self.data().voxel_count); },
          "(nx, ny, nz) uint32 poses per voxel (valid voxel: > 0).")
      .def_property_readonly(
          "voxel_first", [](Map& self) { return self.perVoxel<std::int64_t>("voxel_first", self.data().voxel_first); },
          "(nx, ny, nz) int64 index of the voxel's first pose (a voxel's poses are contiguous).")
      .def(
          "voxel_center",
          [](const Map& self, std::int64_t i, std::int64_t j, std::int64_t k) {
            return vec(self.data().voxelCenter(self.checkedIndex(i, j, k)));
          },
          "i"_a, "j"_a, "k"_a, "(3,) centre of voxel (i, j, k): origin + sigma ((i, j, k) + 1/2). IndexError outside.")
      .def(
          "poses_in_voxel",
          [](const Map& self, std::int64_t i, std::int64_t j, std::int64_t k) {
            const std::size_t v = self.checkedIndex(i, j, k);
            const auto first = static_cast<std::int64_t>(self.data().voxel_first[v]);
            std::vector<std::int64_t> idx(self.data().voxel_count[v]);
            for (std::size_t n = 0; n < idx.size(); ++n) idx[n] = first + static_cast<std::int64_t>(n);
            return owned(std::move(idx), {static_cast<py::ssize_t>(self.data().voxel_count[v])});
          },
          "i"_a, "j"_a, "k"_a,
          "int64 indices of the poses of voxel (i, j, k) (empty when invalid). IndexError outside.")
      .def(
          "voxel_of",
          [](const Map& self, const py::array_t<double, py::array::forcecast>& p) {
            return pointQuery(p,
                              [&](const Eigen::Vector3d& q, const std::string& what) { return self.voxelOf(q, what); });
          },
          "p"_a,
          "(i, j, k) of the voxel containing p (object frame, m): floor((p - origin) / sigma). The grid is the "
          "half-open box [origin, origin + sigma grid); ValueError outside it. p of shape (N, 3): an (N, 3) int32 "
          "array of the rows' voxels.")
      .def(
          "nearest_valid",
          [](const Map& self, const py::array_t<double, py::array::forcecast>& p) {
            return pointQuery(
                p, [&](const Eigen::Vector3d& q, const std::string& what) { return self.nearestValid(q, what); });
          },
          "p"_a,
          "(i, j, k) of the valid voxel nearest to the voxel containing p, by the map's nearest table (distance "
          "between voxel centres; the voxel itself when valid). ValueError when p is outside the grid (see voxel_of); "
          "None when the map has no valid voxel. p of shape (N, 3): an (N, 3) int32 array, one row per point "
          "(-1 rows when the map has no valid voxel); ValueError naming the first row outside the grid.");
}

// ---- Fixture ---------------------------------------------------------------------------------------

std::string configRepr(const fixture::FixtureConfig& c) {
  std::ostringstream s;
  s.precision(17);
  s << "graspmap.FixtureConfig(d1=" << c.d1 << ", d2=" << c.d2 << ", d3=" << c.d3 << ", w_align=" << c.w_align
    << ", w_tot=" << c.w_tot << ", w_roll=" << c.w_roll << ", slerp_hysteresis=" << c.slerp_hysteresis
    << ", max_angular_rate=" << c.max_angular_rate << ", period=" << c.period << ")";
  return s.str();
}

void bindFixture(py::module_& m) {
  py::enum_<fixture::Zone> zone(m, "Zone", "Zones around p_cm by d = |p_msr - p_cm| (DESIGN.md section 4).");
  zone.value("Outer", fixture::Zone::Outer)
      .value("Interpolation", fixture::Zone::Interpolation)
      .value("Buffer", fixture::Zone::Buffer)
      .value("Autonomous", fixture::Zone::Autonomous)
      .value("Grasp", fixture::Zone::Grasp);
  // str(z) is the C++ toString ("autonomous"), as the CLI prints it; replaces (not overloads) enum_'s.
  zone.attr("__str__") = py::cpp_function([](fixture::Zone z) { return std::string(fixture::toString(z)); },
                                          py::name("__str__"), py::is_method(zone));

  const fixture::FixtureConfig def;
  py::class_<fixture::FixtureConfig>(m, "FixtureConfig", "Virtual fixture parameters (m, s, rad).")
      .def(py::init([](double d1, double d2, double d3, double w_align, double w_tot, double w_roll,
                       double slerp_hysteresis, double max_angular_rate, double period) {
             fixture::FixtureConfig c;
             c.d1 = d1, c.d2 = d2, c.d3 = d3, c.w_align = w_align, c.w_tot = w_tot, c.w_roll = w_roll;
             c.slerp_hysteresis = slerp_hysteresis, c.max_angular_rate = max_angular_rate, c.period = period;
             return c;
           }),
           py::kw_only(), "d1"_a = def.d1, "d2"_a = def.d2, "d3"_a = def.d3, "w_align"_a = def.w_align,
           "w_tot"_a = def.w_tot, "w_roll"_a = def.w_roll, "slerp_hysteresis"_a = def.slerp_hysteresis,
           "max_angular_rate"_a = def.max_angular_rate, "period"_a = def.period)
      .def_readwrite("d1", &fixture::FixtureConfig::d1, "autonomous zone radius, m")
      .def_readwrite("d2", &fixture::FixtureConfig::d2, "buffer zone width, m")
      .def_readwrite("d3", &fixture::FixtureConfig::d3, "interpolation zone width, m")
      .def_readwrite("w_align", &fixture::FixtureConfig::w_align, "Eq. 6 weight of theta_align")
      .def_readwrite("w_tot", &fixture::FixtureConfig::w_tot, "Eq. 6 weight of theta_tot")
      .def_readwrite("w_roll", &fixture::FixtureConfig::w_roll, "Eq. 6 weight of theta_roll")
      .def_readwrite("slerp_hysteresis", &fixture::FixtureConfig::slerp_hysteresis, "rad")
      .def_readwrite("max_angular_rate", &fixture::FixtureConfig::max_angular_rate, "rad/s (inf: no limit)")
      .def_readwrite("period", &fixture::FixtureConfig::period, "velocity mapper period, s")
      .def_property_readonly("d_out", &fixture::FixtureConfig::dOut, "d1 + d2 + d3, m")
      .def("validate", &fixture::FixtureConfig::validate, "Raises graspmap.InputError naming the broken rule.")
      .def("__repr__", &configRepr);

  m.def(
      "defaults_from_map", [](const Map& mp, double d3) { return fixture::defaultsFromMap(mp.data(), d3); }, "map"_a,
      "d3"_a = 0.12,
      "FixtureConfig with d1, d2 from the map's zone radii (d1 = inscribed, d1 + d2 = circumscribed), d3 as given.");

  m.def("zone_of", &fixture::zoneOf, "d"_a, "config"_a = def,
        "Zone of the distance d = |p_msr - p_cm| (m): autonomous d <= d1, buffer <= d1 + d2, interpolation <= d_out.");
  m.def("blend_alpha", &fixture::blendAlpha, "d"_a, "config"_a = def,
        "Eq. 9: 0 outside d_out, min(exp(-(d - d1)/d3), 1) inside, 1 in the autonomous zone.");
  m.def("slerp_parameter", &fixture::slerpParameter, "d"_a, "config"_a = def,
        "Corrected Eq. 11: t = (d_out - d)/d3 clamped to [0, 1].");

  py::class_<fixture::Target>(m, "Target", "A target pose chosen by TargetSelector (object frame).")
      .def(py::init<>())
      .def_readwrite("valid", &fixture::Target::valid)
      .def_readwrite("pose", &fixture::Target::pose, "index into the map's poses")
      .def_readwrite("voxel", &fixture::Target::voxel, "flat voxel index, -1 when invalid")
      .def_readwrite("lambda_", &fixture::Target::lambda, "Eq. 6 rating (`lambda` is a Python keyword)")
      .def_property(
          "tcp", [](const fixture::Target& t) { return vec(t.tcp); },
          [](fixture::Target& t, const Eigen::Vector3d& v) { t.tcp = v; }, "(3,) p_targ: the target pose's TCP, m")
      .def_property(
          "position", [](const fixture::Target& t) { return vec(t.position); },
          [](fixture::Target& t, const Eigen::Vector3d& v) { t.position = v; },
          "(3,) the target pose's hand base (wrist) position, m")
      .def_property(
          "orientation", [](const fixture::Target& t) { return wxyz(t.orientation); },
          [](fixture::Target& t, const Eigen::Vector4d& q) { t.orientation = quat(q, "orientation"); },
          "(4,) hand orientation (w, x, y, z)")
      .def("__repr__", [](const fixture::Target& t) {
        return "graspmap.Target(valid=" + std::string(t.valid ? "True" : "False") + ", pose=" + std::to_string(t.pose) +
               ", voxel=" + std::to_string(t.voxel) + ", lambda_=" + num(t.lambda) + ", tcp=" + tup(t.tcp) + ")";
      });

  py::class_<fixture::TargetSelector>(m, "TargetSelector",
                                      "The 100 Hz target selector. Keeps the Map alive while it exists.")
      .def(py::init([](const Map& mp, const fixture::FixtureConfig& c) {
             return std::make_unique<fixture::TargetSelector>(mp.data(), c);
           }),
           "map"_a, "config"_a = def, py::keep_alive<1, 2>(), "Raises graspmap.InputError for an invalid config.")
      .def(
          "select",
          [](fixture::TargetSelector& s, const Eigen::Vector3d& p_msr, const Eigen::Vector4d& q_msr,
             const Eigen::Vector3d& v_user, const Eigen::Vector4d& q_init) {
            return s.select(p_msr, quat(q_msr, "q_msr"), v_user, quat(q_init, "q_init"));
          },
          "p_msr"_a, "q_msr"_a, "v_user"_a, "q_init"_a,
          "p_msr: the hand's TCP (m); q_msr: its orientation (w, x, y, z); v_user: the user's TCP velocity (m/s); "
          "q_init: orientation at the start of the approach. Object frame. The target is frozen while the TCP is "
          "in the autonomous zone (until reset()).")
      .def_property_readonly(
          "map_box",
          [](const fixture::TargetSelector& s) { return py::make_tuple(vec(s.mapBox().min()), vec(s.mapBox().max())); },
          "(min, max) of the box of the map poses' TCPs grown by sigma/2, m.")
      .def("reset", &fixture::TargetSelector::reset)
      .def("__repr__", [](const fixture::TargetSelector& s) {
        return "graspmap.TargetSelector(map_box=(" + tup(s.mapBox().min()) + ", " + tup(s.mapBox().max()) + "))";
      });

  py::class_<fixture::MapperOutput>(m, "MapperOutput", "One VelocityMapper step's command.")
      .def_property_readonly(
          "v_res", [](const fixture::MapperOutput& o) { return vec(o.v_res); }, "(3,) commanded TCP velocity, m/s")
      .def_property_readonly(
          "orientation", [](const fixture::MapperOutput& o) { return wxyz(o.orientation); },
          "(4,) commanded hand orientation (w, x, y, z), rate limited")
      .def_property_readonly(
          "slerp_target", [](const fixture::MapperOutput& o) { return wxyz(o.slerp_target); },
          "(4,) Eq. 10's SLERP(q_init, q_targ, t) (w, x, y, z)")
      .def_readonly("zone", &fixture::MapperOutput::zone)
      .def_readonly("alpha", &fixture::MapperOutput::alpha)
      .def_readonly("t", &fixture::MapperOutput::t)
      .def_readonly("retracting", &fixture::MapperOutput::retracting)
      .def("__repr__", [](const fixture::MapperOutput& o) {
        return "graspmap.MapperOutput(zone=" + std::string(fixture::toString(o.zone)) + ", alpha=" + num(o.alpha) +
               ", t=" + num(o.t) + ", v_res=" + tup(o.v_res) + ", retracting=" + (o.retracting ? "True" : "False") +
               ")";
      });

  py::class_<fixture::VelocityMapper>(m, "VelocityMapper", "The 1 kHz velocity mapper (keeps the SLERP side state).")
      .def(py::init([](const fixture::FixtureConfig& c) {
             c.validate();  // the C++ mapper is noexcept and trusts its config; check it here
             return fixture::VelocityMapper(c);
           }),
           "config"_a = def, "Raises graspmap.InputError for an invalid config.")
      .def(
          "step",
          [](fixture::VelocityMapper& vm, const Eigen::Vector3d& p_msr, const Eigen::Vector4d& q_msr,
             const Eigen::Vector3d& v_user, const Eigen::Vector3d& p_cm, const fixture::Target& target,
             const Eigen::Vector4d& q_init) {
            return vm.step(p_msr, quat(q_msr, "q_msr"), v_user, p_cm, target, quat(q_init, "q_init"));
          },
          "p_msr"_a, "q_msr"_a, "v_user"_a, "p_cm"_a, "target"_a, "q_init"_a,
          "One step. p_msr: the hand's TCP; q_msr: its orientation (w, x, y, z); v_user: the user's TCP velocity; "
          "p_cm: the object's centre; target: from TargetSelector.select; q_init: orientation at the start.");
}

}  // namespace
}  // namespace graspmap::python

PYBIND11_MODULE(_graspmap, m) {
  using namespace graspmap::python;
  m.doc() = "graspmap: graspability maps and the dynamic virtual fixture (docs/python.md)";
  m.attr("__version__") = GRASPMAP_VERSION_STRING;
  m.attr("FORMAT_VERSION") = graspmap::map::kFormatVersion;
  // graspmap.InputError, not graspmap._graspmap.InputError: the public name (tracebacks, reprs).
  py::register_exception<graspmap::InputError>(m, "InputError", PyExc_ValueError).attr("__module__") = "graspmap";
  py::register_exception<graspmap::NotImplementedError>(m, "NotImplementedError", PyExc_NotImplementedError);
  bindMap(m);
  bindFixture(m);
  bindPhysics(m);
  // Classes report the package they are used from (graspmap.Map), as their reprs do.
  for (const char* name : {"Map", "ObjectRecord", "HandRecord", "Zone", "FixtureConfig", "Target", "TargetSelector",
                           "MapperOutput", "VelocityMapper"})
    m.attr(name).attr("__module__") = "graspmap";
}
