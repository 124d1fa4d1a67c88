// graspmap pose: one hand pose through the generator's per-pose pipeline, stage by stage.
#include <cmath>
#include <cstdio>
#include <optional>

#include "common.hpp"
#include "generate_options.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/generate/pose_evaluator.hpp"
#include "graspmap/io/hand_file.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"

namespace graspmap::app {

namespace {

struct PoseArgs {
  std::string object, hand, hand_extra, config, map;
  double scale = 1.0;
  GenerateOverrides generation;  ///< as given to generate
  std::string position, orientation, voxel, contacts;
  std::optional<long long> index, pose;
  bool json = false;
};

std::string vec(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%s, %s, %s)", fixedText(v.x(), 6).c_str(), fixedText(v.y(), 6).c_str(),
                fixedText(v.z(), 6).c_str());
  return b;
}

/// --orientation names none of the set's orientations, but its four numbers read in the order
/// x,y,z,w (ROS, Eigen's coeffs(), scipy) name one: the warning that says which and the order to
/// give (graspmap takes w,x,y,z); "" otherwise. The pose is evaluated as given all the same.
std::string quaternionOrderHint(const generate::PoseEvaluator& ev, const Eigen::Quaterniond& q,
                                const std::string& text) {
  // Read as x,y,z,w, the text's numbers are the quaternion (w, x, y, z) = (4th, 1st, 2nd, 3rd).
  const Eigen::Quaterniond reordered(q.z(), q.w(), q.x(), q.y());
  std::vector<std::string> v = splitList(text);  // four numbers: parseUnitQuaternion read them
  const auto k = ev.findOrientation(reordered, 1e-4);
  if (!k || v.size() != 4) return "";
  for (std::string& x : v) {
    x.erase(0, x.find_first_not_of(" \t"));
    x.erase(x.find_last_not_of(" \t") + 1);
  }
  return "--orientation = '" + text + "' is not one of the " + std::to_string(ev.orientationCount()) +
         " orientations of the configured set (within 1e-4 rad), but as x,y,z,w it is orientation " +
         std::to_string(*k) + ": graspmap takes quaternions as w,x,y,z (--orientation " + v[3] + "," + v[0] + "," +
         v[1] + "," + v[2] + "); evaluated as given";
}

/// What runPose found, for its two outputs (JSON, text).
struct PoseReport {
  const hand::HandModel& hand;
  const object::ObjectModel& obj;
  const std::vector<int>& fingers;  ///< the participating fingers
  const generate::PoseTrace& tr;
  generate::PoseStatus st;
  std::optional<std::size_t> v;  ///< the voxel holding the position (none outside the grid)
  std::array<std::int32_t, 3> ijk;
  Eigen::Vector3d centre;         ///< the voxel's centre
  Eigen::Vector3d position;       ///< the hand frame's origin (the voxel centre for a grid pose)
  std::optional<std::size_t> oi;  ///< the orientation's index in the set (a grid pose)
  Eigen::Quaterniond qs;
  bool grid_pose;                                ///< a voxel centre and an orientation of the set
  bool voxel_ok;                                 ///< in reach (PoseEvaluator::prepareVoxel; a free pose: true)
  const std::vector<std::uint32_t>& given;       ///< --contacts (empty: the search's grasp)
  const std::optional<map::PoseRecord>& stored;  ///< with --map: the map's record of the pose
  long long stored_index;
  bool agrees;  ///< the stored record equals this evaluation
};

void printPoseJson(const PoseReport& report) {
  const auto& [hand, obj, fingers, tr, st, v, ijk, centre, position, oi, qs, grid_pose, voxel_ok, given, stored,
               stored_index, agrees] = report;
  json::Array reach, contacts, ik, parts, icr;
  for (std::size_t f = 0; f < tr.reachable.size(); ++f) {
    reach.push_back(json::Object{{"finger", hand.fingers[static_cast<std::size_t>(fingers[f])].name},
                                 {"samples", tr.reachable[f]}});
  }
  for (std::size_t f = 0; f < tr.contacts.size(); ++f) {
    const auto s = tr.contacts[f];
    contacts.push_back(json::Object{{"finger", hand.fingers[static_cast<std::size_t>(fingers[f])].name},
                                    {"sample", s},
                                    {"point", toJson(obj.samples.points[s])},
                                    {"normal", toJson(obj.samples.normals[s])}});
  }
  for (std::size_t f = 0; f < tr.ik.size(); ++f) {
    json::Array q;
    for (int k = 0; k < tr.q[f].size(); ++k) q.push_back(tr.q[f][k]);
    ik.push_back(json::Object{{"finger", hand.fingers[static_cast<std::size_t>(fingers[f])].name},
                              {"status", hand::toString(tr.ik[f])},
                              {"residual", tr.ik_residual[f]},
                              {"q", q}});
  }
  for (const auto& p : tr.parts) {
    parts.push_back(json::Object{
        {"part", p.name}, {"kind", collision::toString(p.kind)}, {"collides", p.collides}, {"clearance", p.clearance}});
  }
  for (std::size_t f = 0; f < tr.icr_samples.size(); ++f) {
    icr.push_back(json::Object{{"finger", hand.fingers[static_cast<std::size_t>(fingers[f])].name},
                               {"samples", tr.icr_samples[f]},
                               {"area", tr.icr_area[f]}});
  }
  json::Object out{{"status", generate::toString(st)},
                   {"grid_pose", grid_pose},
                   {"position", toJson(position)},
                   {"voxel", !v ? json::Value(nullptr)
                                : json::Value(json::Object{{"index", *v},
                                                           {"ijk", json::Array{ijk[0], ijk[1], ijk[2]}},
                                                           {"centre", toJson(centre)}})},
                   {"orientation", json::Object{{"index", oi ? json::Value(*oi) : json::Value(nullptr)},
                                                {"q", json::Array{qs.w(), qs.x(), qs.y(), qs.z()}}}},
                   {"voxel_in_reach", voxel_ok},
                   {"workspaces_reach_object", tr.workspaces_reach_object},
                   {"reachable", reach},
                   {"palm", !tr.palm_checked ? json::Value(nullptr) : json::Value(tr.palm_clear ? "clear" : "collides")},
                   {"prototype", json::Object{{"found", tr.prototype_found}, {"epsilon", tr.epsilon}, {"contacts", contacts}}},
                   {"ik", ik},
                   {"collision", !tr.collision_checked ? json::Value(nullptr)
                                                       : json::Value(json::Object{{"verdict", collision::toString(tr.collision.verdict)},
                                                                                  {"part", tr.collision_part},
                                                                                  {"other", tr.collision_other}})},
                   {"parts", parts},
                   {"takeable", [&] {
                      json::Array r;
                      for (const auto x : tr.takeable) r.push_back(x);
                      return r;
                    }()},
                   {"rejections", [&] {
                      json::Array r;
                      for (const auto& x : tr.rejections) r.push_back(x);
                      return r;
                    }()},
                   {"icr", icr}};
  if (stored) {
    out.emplace_back("stored_pose", stored_index);
    out.emplace_back("stored_epsilon", static_cast<double>(stored->epsilon));
    out.emplace_back("agrees_with_map", agrees);
  }
  printJson(out);
}

void printPoseText(const PoseReport& report) {
  const auto& [hand, obj, fingers, tr, st, v, ijk, centre, position, oi, qs, grid_pose, voxel_ok, given, stored,
               stored_index, agrees] = report;
  if (grid_pose) {
    std::printf("pose: voxel (%ld, %ld, %ld) centre %s, orientation %zu q = (%s, %s, %s, %s)\n",
                static_cast<long>(ijk[0]), static_cast<long>(ijk[1]), static_cast<long>(ijk[2]), vec(centre).c_str(),
                *oi, fixedText(qs.w(), 6).c_str(), fixedText(qs.x(), 6).c_str(), fixedText(qs.y(), 6).c_str(),
                fixedText(qs.z(), 6).c_str());
  } else {
    const std::string where =
        v ? "in voxel (" + std::to_string(ijk[0]) + ", " + std::to_string(ijk[1]) + ", " + std::to_string(ijk[2]) + ")"
          : "outside the grid";
    std::printf("pose: hand frame at %s, q = (%s, %s, %s, %s): off the grid (%s); every sample tested for reach\n",
                vec(position).c_str(), fixedText(qs.w(), 6).c_str(), fixedText(qs.x(), 6).c_str(),
                fixedText(qs.y(), 6).c_str(), fixedText(qs.z(), 6).c_str(), where.c_str());
  }
  if (!voxel_ok) std::printf("  voxel: out of reach (some finger reaches no sample from it at any orientation)\n");
  if (voxel_ok) {
    std::printf("  1 workspaces reach the object's box: %s\n", tr.workspaces_reach_object ? "yes" : "no");
    for (std::size_t f = 0; f < tr.reachable.size(); ++f) {
      std::printf("  2 reachable samples, %-8s %zu\n",
                  terminalText(hand.fingers[static_cast<std::size_t>(fingers[f])].name).c_str(), tr.reachable[f]);
    }
    if (tr.palm_checked)
      std::printf("  3 palm and resting fingers: %s\n", tr.palm_clear ? "clear" : "collide with the object");
    for (std::size_t f = 0; f < tr.takeable.size(); ++f) {
      std::printf("  5-6 takeable (IK, phalanges clear), %-8s %zu of %zu\n",
                  terminalText(hand.fingers[static_cast<std::size_t>(fingers[f])].name).c_str(), tr.takeable[f],
                  tr.reachable[f]);
    }
    constexpr std::size_t kShown = 12;
    for (std::size_t r = 0; r < tr.rejections.size() && r < kShown; ++r)
      std::printf("      %s\n", terminalText(tr.rejections[r]).c_str());
    if (tr.rejections.size() > kShown)
      std::printf("      ... %zu more (all of them in --json)\n", tr.rejections.size() - kShown);
    if (tr.palm_clear && given.empty())
      std::printf("  4 prototype: %s", tr.prototype_found ? "found" : "no force-closure grasp found\n");
    if (tr.palm_clear && !given.empty())
      std::printf("  4 the given grasp: %s", tr.prototype_found ? "force closure" : "not valid (above)\n");
    if (tr.prototype_found || (tr.palm_clear && !given.empty())) {
      if (tr.prototype_found) std::printf(", epsilon %.6g\n", tr.epsilon);
      for (std::size_t f = 0; f < tr.contacts.size(); ++f) {
        const auto s = tr.contacts[f];
        std::printf("      %-8s sample %u at %s normal %s\n",
                    terminalText(hand.fingers[static_cast<std::size_t>(fingers[f])].name).c_str(), s,
                    vec(obj.samples.points[s]).c_str(), vec(obj.samples.normals[s]).c_str());
      }
    }
    for (std::size_t f = 0; f < tr.ik.size(); ++f) {
      std::printf("  5 IK %-8s %s, residual %.2e m, q =",
                  terminalText(hand.fingers[static_cast<std::size_t>(fingers[f])].name).c_str(),
                  hand::toString(tr.ik[f]), tr.ik_residual[f]);
      for (int k = 0; k < tr.q[f].size(); ++k) std::printf(" %s", fixedText(tr.q[f][k], 4).c_str());
      std::printf("\n");
    }
    if (tr.collision_checked) {
      std::printf("  6 whole hand at q_goal: %s", collision::toString(tr.collision.verdict));
      if (!tr.collision_part.empty())
        std::printf(" (%s%s%s)", terminalText(tr.collision_part).c_str(), tr.collision_other.empty() ? "" : " and ",
                    terminalText(tr.collision_other).c_str());
      std::printf("\n");
      for (const auto& p : tr.parts) {
        std::printf("      %-18s %-9s %s clearance %+.4f m\n", terminalText(p.name).c_str(),
                    collision::toString(p.kind), p.collides ? "COLLIDES" : "clear   ", p.clearance);
      }
    }
    for (std::size_t f = 0; f < tr.icr_samples.size(); ++f) {
      std::printf("  7 reachable ICR %-8s %zu samples, %.3g m^2\n",
                  terminalText(hand.fingers[static_cast<std::size_t>(fingers[f])].name).c_str(), tr.icr_samples[f],
                  tr.icr_area[f]);
    }
  }
  std::printf("verdict: %s\n", generate::toString(st));
  if (stored) {
    std::printf("map: pose %lld (epsilon %.6g): %s\n", stored_index, static_cast<double>(stored->epsilon),
                agrees ? "the stored record equals this evaluation" : "the stored record differs from this evaluation");
  }
}

/// --contacts: one surface sample index per participating finger.
std::vector<std::uint32_t> parseContacts(const std::string& text, std::size_t fingers, std::size_t samples) {
  const std::vector<double> c =
      parseNumberList(text, "--contacts", fingers,
                      "expected " + std::to_string(fingers) + " comma-separated sample indices, one per finger");
  std::vector<std::uint32_t> given;
  for (const double x : c) {
    if (x != std::floor(x) || x < 0 || x >= static_cast<double>(samples)) {
      throw InputError("--contacts = '" + text + "': sample indices are integers in [0, " + std::to_string(samples) +
                       ")");
    }
    given.push_back(static_cast<std::uint32_t>(x));
  }
  return given;
}

int runPose(const PoseArgs& a) {
  const bool by_pose = !a.position.empty() || !a.orientation.empty();
  const bool by_map = !a.map.empty();
  if (by_pose == by_map) throw InputError("pose: give either --position and --orientation, or --map with --voxel [--index] or --pose");
  if (by_pose && (a.position.empty() || a.orientation.empty())) throw InputError("pose: --position and --orientation go together");
  if (by_map && a.voxel.empty() == !a.pose.has_value()) throw InputError("pose: with --map give --voxel i,j,k [--index n] or --pose N");
  if (!by_map && (!a.voxel.empty() || a.pose || a.index)) throw InputError("pose: --voxel, --index and --pose need --map");

  generate::GenerateConfig cfg;
  if (!a.config.empty()) generate::parseGenerateConfig(readFile(a.config, 1 << 20), a.config, cfg);
  a.generation.applyTo(cfg.options);
  const hand::HandModel hand = io::loadHand(a.hand, handExtra(a.hand_extra));
  object::ObjectOptions oo;
  oo.scale = a.scale;
  oo.sampling.spacing = cfg.sample_spacing;
  const object::ObjectModel obj = io::loadObject(a.object, oo);
  for (const auto& w : obj.warnings) warn(w);
  const generate::PoseEvaluator ev(obj, hand, cfg.options);
  const map::GraspMap& grid = ev.emptyMap();

  // The pose to explain: a voxel of the grid and an orientation of the set.
  Eigen::Vector3d position;
  Eigen::Quaterniond orientation;
  std::optional<map::PoseRecord> stored;
  long long stored_index = -1;
  if (by_map) {
    const map::GraspMap m = map::loadMap(a.map);
    if (m.dims.nx != grid.dims.nx || m.dims.ny != grid.dims.ny || m.dims.nz != grid.dims.nz || m.sigma != grid.sigma ||
        !(m.origin - grid.origin).isZero(1e-9) || m.object.sample_points.size() != obj.samples.size()) {
      throw InputError(a.map + ": generated with another object, hand or configuration than the ones given (grid or samples differ)");
    }
    if (a.pose) {
      if (*a.pose < 0 || static_cast<std::size_t>(*a.pose) >= m.poses.size()) {
        throw InputError("--pose = " + std::to_string(*a.pose) + ": the map has " + std::to_string(m.poses.size()) + " poses");
      }
      stored_index = *a.pose;
    } else {
      const Eigen::Vector3d ijk = parseVec3(a.voxel, "--voxel");
      const Eigen::Vector3d r = ijk.array().round();
      if (!(r - ijk).isZero(0.0) || r.minCoeff() < 0 || r.x() >= m.dims.nx || r.y() >= m.dims.ny || r.z() >= m.dims.nz) {
        throw InputError("--voxel = '" + a.voxel + "': integers inside the grid " + std::to_string(m.dims.nx) + " x " +
                         std::to_string(m.dims.ny) + " x " + std::to_string(m.dims.nz) + " required");
      }
      const std::size_t v = m.dims.index(static_cast<std::int32_t>(r.x()), static_cast<std::int32_t>(r.y()), static_cast<std::int32_t>(r.z()));
      const long long n = a.index.value_or(0);
      if (n < 0 || static_cast<std::uint64_t>(n) >= m.voxel_count[v]) {
        throw InputError("--index = " + std::to_string(n) + ": voxel " + a.voxel + " holds " + std::to_string(m.voxel_count[v]) + " poses");
      }
      stored_index = static_cast<long long>(m.voxel_first[v]) + n;
    }
    stored = m.poses[static_cast<std::size_t>(stored_index)];
    position = stored->position.cast<double>();
    orientation = stored->orientation.cast<double>();
  } else {
    position = parseVec3(a.position, "--position");
    orientation = parseUnitQuaternion(a.orientation, "--orientation");
  }
  // A voxel centre and an orientation of the set (within 1e-4 m and rad): the grid's pose, evaluated
  // as generate does; any other pose through the same stages, every sample tested for reach.
  const Eigen::Vector3d g = (position - grid.origin) / grid.sigma;
  const Eigen::Vector3d cell = g.array().floor();
  std::optional<std::size_t> v;
  if (!(cell.minCoeff() < 0 || cell.x() >= grid.dims.nx || cell.y() >= grid.dims.ny || cell.z() >= grid.dims.nz))
    v = grid.dims.index(static_cast<std::int32_t>(cell.x()), static_cast<std::int32_t>(cell.y()),
                        static_cast<std::int32_t>(cell.z()));
  const Eigen::Vector3d centre = v ? grid.voxelCenter(*v) : position;
  const auto oi = ev.findOrientation(orientation, 1e-4);
  const bool grid_pose = v && oi && (centre - position).norm() <= 1e-4;
  if (!oi && !by_map) {
    const std::string hint = quaternionOrderHint(ev, orientation, a.orientation);
    if (!hint.empty()) warn(hint);
  }

  auto scratch = ev.makeScratch();
  generate::PoseTrace tr;
  map::PoseRecord rec;
  generate::PoseStatus st = generate::PoseStatus::Unreachable;
  std::vector<std::uint32_t> given;  // --contacts: the caller's grasp instead of the search's
  if (!a.contacts.empty()) given = parseContacts(a.contacts, ev.fingers().size(), obj.samples.size());
  bool voxel_ok = true;
  if (grid_pose) {
    voxel_ok = ev.prepareVoxel(*scratch, *v);
    if (voxel_ok)
      st = given.empty() ? ev.evaluate(*scratch, *oi, &rec, &tr, false, true)
                         : ev.evaluateGrasp(*scratch, *oi, given, &rec, &tr);
  } else {
    ev.preparePose(*scratch, position, orientation);
    st = given.empty() ? ev.evaluatePose(*scratch, &rec, &tr, true) : ev.evaluatePoseGrasp(*scratch, given, &rec, &tr);
  }
  const bool agrees = stored && given.empty() && st == generate::PoseStatus::Valid && rec == *stored;

  const PoseReport report{
      .hand = hand,
      .obj = obj,
      .fingers = ev.fingers(),
      .tr = tr,
      .st = st,
      .v = v,
      .ijk = grid.dims.ijk(v.value_or(0)),
      .centre = centre,
      .position = grid_pose ? centre : position,
      .oi = grid_pose ? oi : std::nullopt,
      .qs = grid_pose ? ev.orientation(*oi) : orientation,
      .grid_pose = grid_pose,
      .voxel_ok = voxel_ok,
      .given = given,
      .stored = stored,
      .stored_index = stored_index,
      .agrees = agrees,
  };
  if (a.json) {
    printPoseJson(report);
  } else {
    printPoseText(report);
  }
  return stored && !agrees ? 1 : kExitOk;
}

}  // namespace

void addPoseCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static PoseArgs p;
  CLI::App* pc = addCommand(app, "pose");
  pc->add_option("--object", p.object, "Object mesh or point cloud")->required();
  addHandOption(pc, p.hand, p.hand_extra, "Hand description (YAML, or URDF with its extra YAML)")->required();
  pc->add_option("--config", p.config, "Generation configuration (YAML) the map was made with");
  addScale(pc, p.scale);
  addGenerateOverrides(pc, p.generation, false, ", as given to generate");
  pc->add_option("--position", p.position,
                 "Hand frame position x,y,z (m, object frame; any point: a voxel centre is the grid's pose)");
  pc->add_option("--orientation", p.orientation,
                 "Hand orientation qw,qx,qy,qz (any unit quaternion: one of the configured set is the grid's)");
  pc->add_option("--map", p.map, "Take the pose from this map (exit 1 when the stored record differs from the evaluation)");
  pc->add_option("--voxel", p.voxel, "With --map: voxel i,j,k");
  pc->add_option("--index", p.index, "With --map --voxel: pose index within the voxel (default 0)");
  pc->add_option("--pose", p.pose, "With --map: global pose index");
  pc->add_option("--contacts", p.contacts,
                 "Check this grasp instead of searching: one surface sample index per participating finger, i,j,k "
                 "(why is a grasp not in the map?)");
  addJsonFlag(pc, p.json);
  runners.emplace_back(pc, [] { return runPose(p); });
}

}  // namespace graspmap::app
