/// graspmap._models (docs/python.md, "Objects and hands"): object and hand models from their files,
/// with numpy arrays. This extension links the heavy libraries (CGAL, PCL, assimp, NLopt, OctoMap
/// through graspmap::io, graspmap::object and graspmap::hand), so `import graspmap` does not import
/// it: graspmap.load_object and graspmap.load_hand do on their first call.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <Eigen/Geometry>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/hand/hand_model.hpp"
#include "graspmap/hand/kinematics.hpp"
#include "graspmap/io/hand_file.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/object/object_model.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace {

using graspmap::InputError;

void requireFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !ec) {
    errno = ENOENT;
    PyErr_SetFromErrnoWithFilenameObject(PyExc_FileNotFoundError, py::str(path.string()).ptr());
    throw py::error_already_set();
  }
}

/// A read-only (n, 3) float64 array owning a copy of the points.
py::array_t<double> points(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = v[i][k];
  a.attr("flags").attr("writeable") = false;
  return a;
}

py::array_t<double> vec3(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  auto w = a.mutable_unchecked<1>();
  for (int k = 0; k < 3; ++k) w(k) = v[k];
  a.attr("flags").attr("writeable") = false;
  return a;
}

Eigen::Vector3d finiteVec3(const Eigen::Vector3d& v, const char* what) {
  if (!v.allFinite()) throw InputError(std::string(what) + ": not finite");
  return v;
}

class Object {
 public:
  static Object load(const std::filesystem::path& path, double scale, double spacing,
                     const std::optional<Eigen::Vector3d>& gravity) {
    requireFile(path);
    graspmap::object::ObjectOptions o;
    o.scale = scale;
    o.sampling.spacing = spacing;
    if (gravity) {
      const Eigen::Vector3d g = finiteVec3(*gravity, "gravity");
      if (g.norm() < 1e-12) throw InputError("gravity: zero vector");
      o.gravity = g.normalized();
    }
    o.validate();
    return Object(graspmap::io::loadObject(path.string(), o), path.string(), spacing);
  }

  const graspmap::object::ObjectModel& model() const { return m_; }
  const std::string& path() const { return path_; }
  double spacing() const { return spacing_; }

 private:
  Object(graspmap::object::ObjectModel m, std::string path, double spacing)
      : m_(std::move(m)), path_(std::move(path)), spacing_(spacing) {}
  graspmap::object::ObjectModel m_;
  std::string path_;
  double spacing_;
};

const graspmap::hand::Finger& fingerOf(const graspmap::hand::HandModel& h, const std::string& name) {
  const int i = h.fingerIndex(name);
  if (i < 0) {
    std::string names;
    for (const auto& f : h.fingers) names += (names.empty() ? "" : ", ") + f.name;
    throw InputError("finger '" + name + "': not a finger of hand " + h.name + " (" + names + ")");
  }
  return h.fingers[static_cast<std::size_t>(i)];
}

Eigen::VectorXd actuatedJoints(const graspmap::hand::Finger& f, const Eigen::VectorXd& q) {
  if (q.size() != f.dofs())
    throw InputError("q: " + std::to_string(q.size()) + " values, finger " + f.name + " has " +
                     std::to_string(f.dofs()) + " actuated joints");
  if (!q.allFinite()) throw InputError("q: not finite");
  return q;
}

}  // namespace

PYBIND11_MODULE(_models, m) {
  m.doc() =
      "graspmap object and hand models (heavy libraries; imported on first use by graspmap.load_object "
      "and graspmap.load_hand). docs/python.md";
  // The same exception class as the light module's: graspmap.InputError (a reference kept for the
  // interpreter's lifetime: translators are plain functions).
  static PyObject* input_error =
      py::object(py::module_::import("graspmap._graspmap").attr("InputError")).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error, e.what());
    }
  });

  py::class_<Object>(m, "Object",
                     "An object model built from a mesh or point cloud file (graspmap object info). Metres, object "
                     "frame; arrays are read-only copies.")
      .def_property_readonly("path", &Object::path)
      .def_property_readonly("name", [](const Object& o) { return o.model().name; })
      .def_property_readonly(
          "kind",
          [](const Object& o) { return o.model().kind == graspmap::object::ObjectKind::Mesh ? "mesh" : "point_cloud"; })
      .def_property_readonly(
          "vertices",
          [](const Object& o) -> py::object {
            if (!o.model().mesh) return py::none();
            return points(o.model().mesh->vertices);
          },
          "(V, 3) float64, m: the welded, outward-oriented mesh (None for a point cloud).")
      .def_property_readonly(
          "faces",
          [](const Object& o) -> py::object {
            if (!o.model().mesh) return py::none();
            const auto& f = o.model().mesh->faces;
            py::array_t<std::uint32_t> a({static_cast<py::ssize_t>(f.size()), py::ssize_t{3}});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < f.size(); ++i)
              for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = f[i][static_cast<std::size_t>(k)];
            a.attr("flags").attr("writeable") = false;
            return a;
          },
          "(F, 3) uint32 vertex indices (None for a point cloud).")
      .def_property_readonly("watertight", [](const Object& o) { return o.model().watertight; })
      .def_property_readonly(
          "volume", [](const Object& o) { return o.model().volume; }, "m^3 for a watertight mesh, else None.")
      .def_property_readonly(
          "surface_area", [](const Object& o) { return o.model().surface_area; }, "m^2")
      .def_property_readonly("center_of_mass", [](const Object& o) { return vec3(o.model().center_of_mass); })
      .def_property_readonly(
          "center_of_mass_method", [](const Object& o) { return o.model().center_of_mass_method; },
          "'solid' (exact, watertight mesh) or 'surface' (area-weighted surface centroid).")
      .def_property_readonly("gravity", [](const Object& o) { return vec3(o.model().gravity); })
      .def_property_readonly("bbox_min", [](const Object& o) { return vec3(o.model().bbox.min()); })
      .def_property_readonly("bbox_max", [](const Object& o) { return vec3(o.model().bbox.max()); })
      .def_property_readonly(
          "samples", [](const Object& o) { return points(o.model().samples.points); },
          "(S, 3) float64 surface samples (Poisson disk at sample_spacing), m.")
      .def_property_readonly(
          "normals", [](const Object& o) { return points(o.model().samples.normals); },
          "(S, 3) float64 outward unit normals of the samples.")
      .def_property_readonly("sample_spacing", &Object::spacing)
      .def_property_readonly(
          "cylinder",
          [](const Object& o) {
            const auto& c = o.model().cylinder;
            return py::dict("radius"_a = c.radius, "h_top"_a = c.h_top, "h_bottom"_a = c.h_bottom,
                            "object_top"_a = c.object_top, "object_bottom"_a = c.object_bottom);
          },
          "The inscribed cylinder along gravity through the centre of mass (r_c, h_t, h_b; m).")
      .def_property_readonly(
          "torque_scale", [](const Object& o) { return o.model().torque_scale; }, "m")
      .def_property_readonly("warnings", [](const Object& o) { return o.model().warnings; })
      .def(
          "inside", [](const Object& o, const Eigen::Vector3d& p) { return o.model().inside(finiteVec3(p, "p")); },
          "p"_a, "Inside the solid (closed meshes only; graspmap.InputError otherwise).")
      .def(
          "signed_distance",
          [](const Object& o, const Eigen::Vector3d& p) { return o.model().signedDistance(finiteVec3(p, "p")); }, "p"_a,
          "Signed distance to the surface, m (negative inside).")
      .def("__repr__", [](const Object& o) {
        return "<graspmap.Object " + o.model().name + ": " + std::to_string(o.model().samples.size()) + " samples>";
      });

  m.def("load_object", &Object::load, "path"_a, "scale"_a = 1.0, "spacing"_a = 0.003, "gravity"_a = py::none(),
        "Loads a mesh (PLY, OFF, OBJ, STL) or point cloud (PCD, PLY without faces) and builds its model, as "
        "`graspmap object info` does. FileNotFoundError for a missing file, graspmap.InputError for a bad one.");

  py::class_<graspmap::hand::Finger>(m, "Finger", "One finger of a hand model.")
      .def_readonly("name", &graspmap::hand::Finger::name)
      .def_property_readonly("dofs", &graspmap::hand::Finger::dofs, "Actuated joints.")
      .def_property_readonly("joint_names",
                             [](const graspmap::hand::Finger& f) {
                               std::vector<std::string> n;
                               for (const auto& j : f.joints) n.push_back(j.name);
                               return n;
                             })
      .def_property_readonly("actuated",
                             [](const graspmap::hand::Finger& f) {
                               std::vector<bool> a;
                               for (const auto& j : f.joints) a.push_back(j.actuated());
                               return a;
                             })
      .def_property_readonly("lower", &graspmap::hand::Finger::lowerLimits, "Actuated joints' lower limits, rad.")
      .def_property_readonly("upper", &graspmap::hand::Finger::upperLimits, "Actuated joints' upper limits, rad.")
      .def_property_readonly("rest", &graspmap::hand::Finger::restConfiguration, "Rest configuration, rad.")
      .def("__repr__", [](const graspmap::hand::Finger& f) {
        return "<graspmap.Finger " + f.name + ": " + std::to_string(f.dofs()) + " actuated of " +
               std::to_string(f.joints.size()) + " joints>";
      });

  py::class_<graspmap::hand::HandModel>(m, "Hand", "A hand model read from its YAML (docs/hand-format.md).")
      .def_readonly("name", &graspmap::hand::HandModel::name)
      .def_readonly("source", &graspmap::hand::HandModel::source)
      .def_readonly("fingertip_radius", &graspmap::hand::HandModel::fingertip_radius)
      .def_property_readonly(
          "tcp", [](const graspmap::hand::HandModel& h) { return vec3(h.tcp); },
          "Tool centre point in the hand frame, m.")
      .def_readonly("fingers", &graspmap::hand::HandModel::fingers)
      .def("reach", &graspmap::hand::HandModel::reach, "Bound on the distance from the hand origin to a fingertip, m.")
      .def(
          "fingertip",
          [](const graspmap::hand::HandModel& h, const std::string& finger, const Eigen::VectorXd& q) {
            const auto& f = fingerOf(h, finger);
            return graspmap::hand::fingertipPosition(f, actuatedJoints(f, q));
          },
          "finger"_a, "q"_a, "Fingertip sphere centre in the hand frame for the actuated joints q (rad), m.")
      .def(
          "fingertip_jacobian",
          [](const graspmap::hand::HandModel& h, const std::string& finger, const Eigen::VectorXd& q) {
            const auto& f = fingerOf(h, finger);
            return Eigen::MatrixXd(graspmap::hand::fingertipJacobian(f, actuatedJoints(f, q)));
          },
          "finger"_a, "q"_a, "d fingertip / d q (3 x dofs), hand frame.")
      .def("__repr__", [](const graspmap::hand::HandModel& h) {
        return "<graspmap.Hand " + h.name + ": " + std::to_string(h.fingers.size()) + " fingers>";
      });

  m.def(
      "load_hand",
      [](const std::filesystem::path& path, const std::optional<std::filesystem::path>& extra) {
        requireFile(path);
        if (extra) requireFile(*extra);
        return graspmap::io::loadHand(path.string(),
                                      extra ? std::optional<std::string>(extra->string()) : std::nullopt);
      },
      "path"_a, "extra"_a = std::nullopt,
      "Reads a hand: YAML, or URDF with its extra YAML (`extra`, default beside it: stem + .hand.yaml). "
      "FileNotFoundError for a missing file, graspmap.InputError for a bad one.");
  for (const char* name : {"Object", "Finger", "Hand"}) m.attr(name).attr("__module__") = "graspmap";
}
