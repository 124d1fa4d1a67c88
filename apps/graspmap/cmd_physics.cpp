// graspmap physics: stored grasps of a map through the MuJoCo protocol (docs/physics.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/physics/grasp_check.hpp"

namespace graspmap::app {

namespace {

struct PhysicsArgs {
  std::string map, object, hand;
  std::optional<long long> pose, top;
  std::string poses;
  std::optional<double> mu;
  double density = 500.0;
  double resolution = 0.001;
  std::string output, mjcf;
  bool json = false;
};

std::string provenanceValue(const map::GraspMap& m, const std::string& key) {
  for (const auto& [k, v] : m.provenance)
    if (k == key) return v;
  return "";
}

std::string g6(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

/// The selected pose indices, validated against the map.
std::vector<std::size_t> selectPoses(const PhysicsArgs& a, const map::GraspMap& m) {
  const std::size_t n = m.poses.size();
  std::vector<std::size_t> out;
  auto check = [&](double v, const std::string& field) {
    if (v != std::floor(v) || v < 0 || v >= static_cast<double>(n)) {
      throw InputError(field + " = " + numberText(v) + ": must be a pose index in [0, " + std::to_string(n) +
                       ") (the map has " + std::to_string(n) + " poses)");
    }
    return static_cast<std::size_t>(v);
  };
  if (a.pose) {
    out.push_back(check(static_cast<double>(*a.pose), "--pose"));
  } else if (!a.poses.empty()) {
    const std::size_t count = splitList(a.poses).size();
    for (const double v : parseNumberList(a.poses, "--poses", count, "expected comma-separated pose indices i,j,..")) {
      out.push_back(check(v, "--poses"));
    }
  } else {
    // The K poses of highest epsilon (ties: lower index first).
    out.resize(n);
    std::iota(out.begin(), out.end(), std::size_t{0});
    std::stable_sort(out.begin(), out.end(),
                     [&](std::size_t x, std::size_t y) { return m.poses[x].epsilon > m.poses[y].epsilon; });
    out.resize(std::min<std::size_t>(n, static_cast<std::size_t>(*a.top)));
  }
  return out;
}

int runPhysics(const PhysicsArgs& a) {
  const int selectors = (a.pose ? 1 : 0) + (a.poses.empty() ? 0 : 1) + (a.top ? 1 : 0);
  if (selectors != 1) throw InputError("physics: give exactly one of --pose N, --poses i,j,.. or --top K");
  physics::PhysicsOptions opt;
  opt.density = a.density;
  opt.decomposition.resolution = a.resolution;
  if (a.mu) opt.mu = *a.mu;
  opt.validate();  // physics.density = ...: must be > 0, before any file is read
  if (!a.output.empty()) checkOutputFile(a.output);
  if (!a.mjcf.empty()) checkOutputFile(a.mjcf);

  const map::GraspMap m = map::loadMap(a.map);
  const std::vector<std::size_t> selected = selectPoses(a, m);
  if (!a.mjcf.empty() && selected.size() != 1) {
    throw InputError("--mjcf: writes the scene of one pose; " + std::to_string(selected.size()) +
                     " poses are selected");
  }
  if (!a.mu) {
    const std::string mu = provenanceValue(m, "generate.mu");
    if (!mu.empty()) opt.mu = std::stod(mu);
  }

  // The object and hand the map was generated from (xxh3 of the files as recorded in the provenance).
  const std::string object_bytes = readFile(a.object, io::LoadLimits{}.max_file_bytes);
  const std::string object_hash = provenanceValue(m, "object.xxh3");
  if (!object_hash.empty() && map::xxh3Hex(object_bytes) != object_hash) {
    throw InputError(a.object + ": not the object of " + a.map + " (xxh3 " + map::xxh3Hex(object_bytes) +
                     ", the map's " + provenanceValue(m, "object.file") + " has " + object_hash + ")");
  }
  const std::string hand_bytes = readFile(a.hand, std::size_t{1} << 24);
  const std::string hand_hash = provenanceValue(m, "hand.xxh3");
  if (!hand_hash.empty() && map::xxh3Hex(hand_bytes) != hand_hash) {
    throw InputError(a.hand + ": not the hand of " + a.map + " (xxh3 " + map::xxh3Hex(hand_bytes) + ", the map's " +
                     provenanceValue(m, "hand.file") + " has " + hand_hash + ")");
  }
  const hand::HandModel hand = io::parseHandYaml(hand_bytes, a.hand);
  object::ObjectOptions oo;
  const std::string scale = provenanceValue(m, "object.scale");
  if (!scale.empty()) oo.scale = std::stod(scale);
  const object::ObjectModel obj = io::loadObject(a.object, oo);
  for (const auto& w : obj.warnings) warn(w);
  const physics::ObjectBody body = physics::makeObjectBody(obj, opt);

  // Voxel of every pose (for the report).
  std::vector<std::size_t> voxel_of(m.poses.size(), 0);
  for (std::size_t v = 0; v < m.voxel_count.size(); ++v) {
    for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) voxel_of[m.voxel_first[v] + k] = v;
  }

  std::string csv =
      "pose,voxel,epsilon,pass,failure,penetration_open_m,penetration_goal_m,closing_displacement_m,closing_rotation_"
      "rad,contacts";
  for (const char* d : physics::kDirectionNames) csv += std::string(",displacement") + d + "_m,rotation" + d + "_rad";
  csv += "\n";
  json::Array results;
  std::size_t passed = 0;
  std::string mjcf_text;
  if (!a.json && !globals().quiet) {
    std::printf("physics: %zu pose(s) of %s, object %s (%zu boxes of %s m, mass %.4g kg), mu %s, push %.4g N\n",
                selected.size(), a.map.c_str(), a.object.c_str(), body.decomposition.boxes.size(),
                numberText(opt.decomposition.resolution).c_str(), body.mass, numberText(opt.mu).c_str(),
                opt.force_per_kg * body.mass);
  }
  for (const std::size_t i : selected) {
    const map::PoseRecord& p = m.poses[i];
    const physics::GraspPose gp = physics::graspPoseFromRecord(hand, m.fingers, p.orientation.cast<double>(),
                                                               p.position.cast<double>(), p.q_goal);
    const std::string xml = physics::buildMjcf(hand, body, gp, opt);
    if (!a.mjcf.empty()) mjcf_text = xml;
    const physics::GraspCheckResult r = physics::checkGrasp(xml, hand, gp, opt);
    passed += r.pass ? 1 : 0;
    std::string line = std::to_string(i) + "," + std::to_string(voxel_of[i]) + "," + g6(p.epsilon) + "," +
                       (r.pass ? "1" : "0") + ",\"" + r.failure + "\"," + g6(r.penetration_open) + "," +
                       g6(r.penetration_goal) + "," + g6(r.closing_displacement) + "," + g6(r.closing_rotation) + "," +
                       std::to_string(r.contacts_closed);
    json::Array pushes;
    double worst_d = 0.0, worst_r = 0.0;
    for (std::size_t d = 0; d < 6; ++d) {
      line += "," + g6(r.pushes[d].max_displacement) + "," + g6(r.pushes[d].max_rotation);
      worst_d = std::max(worst_d, r.pushes[d].max_displacement);
      worst_r = std::max(worst_r, r.pushes[d].max_rotation);
      pushes.push_back(json::Object{{"direction", physics::kDirectionNames[d]},
                                    {"max_displacement", r.pushes[d].max_displacement},
                                    {"max_rotation", r.pushes[d].max_rotation}});
    }
    csv += line + "\n";
    if (a.json) {
      results.push_back(json::Object{{"pose", i},
                                     {"voxel", voxel_of[i]},
                                     {"epsilon", static_cast<double>(p.epsilon)},
                                     {"pass", r.pass},
                                     {"failure", r.failure},
                                     {"simulated", r.simulated},
                                     {"penetration_open", r.penetration_open},
                                     {"penetration_goal", r.penetration_goal},
                                     {"closing_displacement", r.closing_displacement},
                                     {"closing_rotation", r.closing_rotation},
                                     {"contacts", r.contacts_closed},
                                     {"pushes", pushes}});
    } else if (!globals().quiet) {
      std::printf("pose %zu (voxel %zu, epsilon %.4g): %s  worst %.4f m, %.2f deg  contacts %d%s%s\n", i, voxel_of[i],
                  static_cast<double>(p.epsilon), r.pass ? "PASS" : "FAIL", worst_d, worst_r * 180.0 / M_PI,
                  r.contacts_closed, r.failure.empty() ? "" : "  ", r.failure.c_str());
    }
  }
  if (!a.output.empty()) writeFileAtomic(a.output, csv);
  if (!a.mjcf.empty()) writeFileAtomic(a.mjcf, mjcf_text);
  if (a.json) {
    printJson(json::Object{{"map", a.map},
                           {"mu", opt.mu},
                           {"density", opt.density},
                           {"object_mass", body.mass},
                           {"boxes", body.decomposition.boxes.size()},
                           {"resolution", opt.decomposition.resolution},
                           {"push_force", opt.force_per_kg * body.mass},
                           {"poses", selected.size()},
                           {"passed", passed},
                           {"results", results}});
  } else if (!globals().quiet) {
    std::printf("passed %zu of %zu (%.1f%%)\n", passed, selected.size(),
                selected.empty() ? 0.0 : 100.0 * static_cast<double>(passed) / static_cast<double>(selected.size()));
  }
  return kExitOk;
}

}  // namespace

void addPhysicsCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static PhysicsArgs p;
  CLI::App* pc = app.add_subcommand(
      "physics",
      "Stored grasps in MuJoCo: close the fingers to q_goal, push the object along +-x, +-y, +-z (docs/physics.md)");
  pc->add_option("map", p.map, "Map file (.gmap)")->required();
  pc->add_option("--object", p.object, "The object's mesh the map was generated from (xxh3 checked)")->required();
  pc->add_option("--hand", p.hand, "The hand file the map was generated from (xxh3 checked)")->required();
  pc->add_option("--pose", p.pose, "One pose index");
  pc->add_option("--poses", p.poses, "Pose indices i,j,..");
  pc->add_option("--top", p.top, "The K poses of highest epsilon in the map")->check(inRange("--top", 1, 1000000000));
  pc->add_option("--mu", p.mu, "Friction coefficient (default: the map's generate.mu)");
  pc->add_option("--density", p.density, "Object density, kg/m^3")->capture_default_str();
  pc->add_option("--resolution", p.resolution, "Voxel edge of the object's box decomposition, m")
      ->capture_default_str();
  addOutput(pc, p.output, "CSV with one line per pose");
  pc->add_option("--mjcf", p.mjcf, "Write the MuJoCo scene (MJCF) of the one selected pose");
  addJsonFlag(pc, p.json);
  runners.emplace_back(pc, [] { return runPhysics(p); });
}

}  // namespace graspmap::app
