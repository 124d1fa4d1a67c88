/// graspmap.physics_labels (docs/python.md "Physics labels"): a map's physics results
/// (`graspmap physics -o R.gphys`, docs/physics.md) as numpy arrays, one entry per map pose. The
/// results are read and checked by the C++ reader (map::parsePhysicsResults) and must belong to the
/// map (map::checkResultsMatchMap: the xxh3 of the map file's bytes and its pose count). Light: the
/// map library only.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace graspmap::python {

namespace {

template <class T>
py::array_t<T> array(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  a.attr("flags").attr("writeable") = false;
  return a;
}

py::dict physicsLabels(const std::string& map_path, const std::string& results_path, std::optional<double> mu) {
  const std::string map_bytes = readFile(map_path);
  const map::GraspMap m = map::parseMap(map_bytes, map_path);
  const map::PhysicsResults r = map::loadPhysicsResults(results_path);
  map::checkResultsMatchMap(r, results_path, map::xxh3Hex(map_bytes), m.poses.size(), map_path);
  std::size_t k = 0;
  if (mu) {
    const int at = r.muIndex(*mu);
    if (at < 0) {
      std::string have;
      for (const double v : r.mu) have.append(have.empty() ? "" : ", ").append(numberText(v));  // GCC 12 -Wrestrict
      throw InputError("mu = " + numberText(*mu) + ": " + results_path + " holds results for mu " + have + " only");
    }
    k = static_cast<std::size_t>(at);
  }
  const std::size_t n = m.poses.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::int8_t> passed(n, -1);
  std::vector<std::uint8_t> failure(n, 0), trials(n, 0), held(n, 0);
  std::vector<float> worst_d(n, nan), worst_r(n, nan), robustness(n, -1.0f);
  for (const map::PhysicsPoseResult& p : r.results.at(k)) {
    passed[p.pose] = p.pass ? 1 : 0;
    failure[p.pose] = p.failure;
    if (p.simulated) {
      worst_d[p.pose] = p.worstDisplacement();
      worst_r[p.pose] = p.worstRotation();
    }
    trials[p.pose] = p.robustness_trials;
    held[p.pose] = p.robustness_held;
    if (p.robustness_trials > 0) robustness[p.pose] = static_cast<float>(p.robustness());
  }
  py::dict settings;
  for (const auto& [key, value] : r.settings) settings[py::str(key)] = value;
  py::list names;
  for (std::uint8_t c = 0; c < map::kPhysicsFailureCodes; ++c) names.append(map::failureName(c));
  py::dict out;
  out["mu"] = r.mu[k];
  out["mu_values"] = r.mu;
  out["checked"] = r.poses.size();
  out["passed"] = array(passed);
  out["failure"] = array(failure);
  out["failure_names"] = names;
  out["worst_displacement"] = array(worst_d);
  out["worst_rotation"] = array(worst_r);
  out["robustness_trials"] = array(trials);
  out["robustness_held"] = array(held);
  out["robustness"] = array(robustness);
  out["settings"] = settings;
  return out;
}

}  // namespace

void bindPhysics(py::module_& m) {
  m.def("physics_labels", &physicsLabels, "map_path"_a, "results_path"_a, "mu"_a = py::none(),
        "The physics results of a map (graspmap physics -o R.gphys) per map pose, as read-only numpy arrays: "
        "passed (int8: 1 held, 0 failed, -1 not checked), failure (uint8 code; failure_names), worst_displacement "
        "(m) and worst_rotation (rad; NaN: not simulated), robustness_trials, robustness_held, robustness (held "
        "fraction; -1: not measured); with mu (the friction of the set, default the first), mu_values, checked "
        "and settings. graspmap.InputError when the results are of another map or mu is not in them.");
}

}  // namespace graspmap::python
