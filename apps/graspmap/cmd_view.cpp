// graspmap view: a map as a static page for the browser (docs/viewer.md). In graspmap-full
// because --object reads meshes with the io library; the page writer itself is light (maptools).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/io/map_view.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"

namespace graspmap::app {

namespace {

struct ViewArgs {
  std::string map;
  std::string out;
  std::optional<std::string> object;
  std::optional<double> scale;
  std::vector<std::string> trajectories;
  std::optional<std::string> physics;
  std::optional<double> physics_mu;
  std::string three_js = io::defaultThreeJsDirectory();
  bool json = false;
};

/// The object's mesh in metres: --scale, or the scale the map was generated with.
io::ViewMesh viewMesh(const ViewArgs& a, const map::GraspMap& m) {
  const std::string bytes = readFile(*a.object, io::LoadLimits{}.max_file_bytes);
  if (io::detectObjectKind(*a.object, bytes) == io::ObjectFileKind::PointCloud)
    throw InputError(*a.object + ": a point cloud, not a mesh (without --object the page shows the map's " +
                     std::to_string(m.object.sample_points.size()) + " surface samples)");
  const std::string map_hash = m.provenanceValue("object.xxh3");
  if (!map_hash.empty() && map::xxh3Hex(bytes) != map_hash)
    warn(*a.object + ": not the file the map was generated from (xxh3 " + map::xxh3Hex(bytes) + ", the map's " +
         m.provenanceValue("object.file") + " has " + map_hash + ")");
  double scale = 1.0;
  const std::string map_scale = m.provenanceValue("object.scale");
  if (a.scale) {
    scale = *a.scale;
  } else if (!map_scale.empty()) {
    scale = std::stod(map_scale);
  }
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw InputError("--scale: " + numberText(scale) + " (must be a finite number > 0)");
  if (a.scale && !map_scale.empty() && std::abs(*a.scale - std::stod(map_scale)) > 1e-12 * *a.scale)
    warn("--scale " + numberText(*a.scale) + " differs from the map's object.scale " + map_scale);
  const object::TriangleMesh mesh =
      io::parseMesh(bytes, std::filesystem::path(*a.object).extension().string().substr(1), *a.object);
  io::ViewMesh out;
  out.faces = mesh.faces;
  for (const auto& v : mesh.vertices) out.vertices.push_back((scale * v).cast<float>());
  return out;
}

int runView(const ViewArgs& a) {
  const map::GraspMap m = map::loadMap(a.map);
  io::ViewInput in;
  in.map = &m;
  in.map_name = std::filesystem::path(a.map).filename().string();
  if (a.object) in.mesh = viewMesh(a, m);
  if (a.physics_mu && !a.physics) throw InputError("--physics-mu needs --physics");
  std::optional<map::PhysicsResults> physics;
  if (a.physics) {
    physics = loadPhysicsForMap(*a.physics, a.map, m);
    in.physics = &*physics;
    in.physics_mu = physicsMuIndex(*physics, a.physics_mu, *a.physics);
  }
  for (const std::string& t : a.trajectories) {
    // A replay output directory stands for its trajectory.csv.
    std::error_code ec;
    const std::string path =
        std::filesystem::is_directory(t, ec) ? (std::filesystem::path(t) / "trajectory.csv").string() : t;
    in.trajectories.push_back(io::parseTrajectoryCsv(readFile(path, std::size_t{2} << 30), path, m.poses.size()));
  }
  const std::vector<std::pair<std::string, std::string>> files = io::viewFiles(in, a.three_js);
  std::vector<std::string> file_names;
  for (const auto& f : files) file_names.push_back(f.first);
  checkOutputDirectory(a.out, file_names);  // every check before the directory is made
  prepareOutputDirectory(a.out);
  const std::filesystem::path dir(a.out);
  AtomicFileSet set;  // the page works only with all of its files
  std::size_t total = 0;
  for (const auto& [name, bytes] : files) {
    set.add((dir / name).string(), bytes);
    total += bytes.size();
  }
  set.commit();
  const std::string index = std::filesystem::absolute(dir / "index.html").lexically_normal().string();
  if (a.json) {
    json::Array names;
    for (const auto& f : files) names.emplace_back(f.first);
    printJson(json::Object{{"index", index},
                           {"files", names},
                           {"bytes", total},
                           {"valid_voxels", m.validVoxels()},
                           {"poses", m.poses.size()},
                           {"mesh", in.mesh.has_value()},
                           {"trajectories", in.trajectories.size()},
                           {"physics", a.physics ? json::Value(*a.physics) : json::Value(nullptr)}});
  } else {
    std::printf(
        "wrote %zu files (%s MB) to %s: %zu valid voxels, %zu poses%s%s\nopen file://%s\n", files.size(),
        fixedText(static_cast<double>(total) / 1e6, 1).c_str(), a.out.c_str(), m.validVoxels(), m.poses.size(),
        in.mesh ? ", the object's mesh" : ", the object's surface samples",
        in.trajectories.empty() ? "" : (", " + std::to_string(in.trajectories.size()) + " trajectories").c_str(),
        index.c_str());
  }
  return kExitOk;
}

}  // namespace

void addViewCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static ViewArgs v;
  CLI::App* vc = addCommand(app, "view");
  vc->add_option("map", v.map, "Map file (.gmap)")->required();
  addOutput(vc, v.out, "Directory for index.html, viewer.js, data.js and three.js")->required();
  vc->add_option("--object", v.object,
                 "The object's mesh (the map's file: its xxh3 is checked); without it the page shows the map's "
                 "surface samples");
  vc->add_option("--scale", v.scale, "Scale of --object to metres (default: the map's object.scale)");
  vc->add_option("--trajectory", v.trajectories,
                 "A replay's trajectory.csv or its output directory (graspmap replay -o DIR); repeatable");
  vc->add_option("--physics", v.physics,
                 "Physics results of this map (graspmap physics -o): colour by holds and robustness, labels per pose");
  vc->add_option("--physics-mu", v.physics_mu, "With --physics: the friction of the labels (default: the first)");
  vc->add_option("--three-js", v.three_js,
                 "three.js directory with build/three.min.js and examples/js/controls/OrbitControls.js")
      ->capture_default_str();
  addJsonFlag(vc, v.json, "Machine-readable summary");
  runners.emplace_back(vc, [] { return runView(v); });
}

}  // namespace graspmap::app
