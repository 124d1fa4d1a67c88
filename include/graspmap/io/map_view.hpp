#pragma once
/// The browser viewer of a map (docs/viewer.md): a self-contained static page (index.html,
/// viewer.js, data.js, three.js) that shows the object, the valid voxels coloured by epsilon or
/// s_ricr (paper Fig. 1), the poses of a clicked voxel and replayed trajectories. It opens from
/// file:// without a network or a server: the data is a script (data.js) holding a JSON header
/// and one base64 little-endian binary block, because browsers refuse fetch() on file:// pages.
/// Light: Eigen and the map reader only.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"

namespace graspmap::io {

/// The object's surface for the page (object frame, m); graspmap::object is not needed.
struct ViewMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

/// A TCP path from `graspmap replay -o DIR` (DIR/trajectory.csv).
struct ViewTrajectory {
  std::string name;                  ///< shown in the page (the file name)
  std::vector<float> t;              ///< s
  std::vector<Eigen::Vector3f> tcp;  ///< object frame, m
  std::vector<std::uint8_t> zone;    ///< fixture::Zone as its number (outer 0 .. grasp 4)
  std::vector<std::int32_t> target;  ///< pose index the selector chose, -1 for none
};

/// Reads a replay trajectory CSV (header `t,x,y,z,qw,qx,qy,qz,zone,...,target,...`: the columns
/// t, x, y, z, zone and target are used, found by name). Errors name `source`, the line and the
/// column: a missing column, a non-finite or unparsable number, an unknown zone, time going back,
/// a target outside [-1, pose_count), no rows, more than 10 million rows.
[[nodiscard]] ViewTrajectory parseTrajectoryCsv(const std::string& text, const std::string& source,
                                                std::size_t pose_count);

struct ViewInput {
  const map::GraspMap* map = nullptr;
  std::string map_name;          ///< shown as the page title
  std::optional<ViewMesh> mesh;  ///< without it the page draws the map's surface samples
  std::vector<ViewTrajectory> trajectories;
  /// Physics results of the map (checked by the caller): each pose's label at friction index
  /// physics_mu, and the voxels coloured by "holds" and by robustness.
  const map::PhysicsResults* physics = nullptr;
  std::size_t physics_mu = 0;
};

/// What the page reports once it has drawn (the test's oracle): the valid voxel and pose counts.
inline constexpr const char* kViewFormat = "graspmap-view 1";

/// data.js: `window.GRASPMAP_VIEW = {header: {...}, data: "<base64>"};` with the arrays listed in
/// docs/viewer.md. Deterministic: the same input gives the same bytes.
[[nodiscard]] std::string viewData(const ViewInput& input);

/// The page's own files (index.html, viewer.js), compiled into the library.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> viewPageFiles();

/// Where three.js is found by default (Debian's libjs-three: build/three.min.js and
/// examples/js/controls/OrbitControls.js under this directory).
[[nodiscard]] std::string defaultThreeJsDirectory();

/// Every file of the page, name -> bytes: the page files, data.js, three.min.js,
/// OrbitControls.js and three.js's licence, read from `three_dir` (InputError naming the missing
/// file and the package to install).
[[nodiscard]] std::vector<std::pair<std::string, std::string>> viewFiles(const ViewInput& input,
                                                                         const std::string& three_dir);

}  // namespace graspmap::io
