// graspmap physics: stored grasps of a map through the MuJoCo protocol (docs/physics.md).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"
#include "graspmap/physics/grasp_check.hpp"
#include "graspmap/version.hpp"

namespace graspmap::app {

namespace {

struct PhysicsArgs {
  std::string map, object, hand;
  std::optional<long long> pose, top, top_global;
  std::string poses;
  bool all = false;
  std::string mu;
  double density = 500.0;
  double resolution = 0.001;
  double squeeze_force = 10.0;
  double approach = 0.01;
  bool open_start = false;
  bool torque = false;
  long long threads = 0;
  std::string output, csv, mjcf, trajectory;
  bool json = false;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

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

/// The selected pose indices (ascending, unique), validated against the map.
std::vector<std::size_t> selectPoses(const PhysicsArgs& a, const map::GraspMap& m) {
  const std::size_t n = m.poses.size();
  std::vector<std::size_t> out;
  auto check = [&](double v, const std::string& field) {
    if (v != std::floor(v) || v < 0 || v >= static_cast<double>(n)) {
      throw InputError(field + " = " + numberText(v) + ": must be a pose index in [0, " + std::to_string(n) + ") (the map has " +
                       std::to_string(n) + " poses)");
    }
    return static_cast<std::size_t>(v);
  };
  auto byEpsilon = [&](std::size_t x, std::size_t y) {
    return m.poses[x].epsilon != m.poses[y].epsilon ? m.poses[x].epsilon > m.poses[y].epsilon : x < y;
  };
  if (a.pose) {
    out.push_back(check(static_cast<double>(*a.pose), "--pose"));
  } else if (!a.poses.empty()) {
    const std::size_t count = splitList(a.poses).size();
    for (const double v : parseNumberList(a.poses, "--poses", count, "expected comma-separated pose indices i,j,..")) {
      out.push_back(check(v, "--poses"));
    }
  } else if (a.all) {
    out.resize(n);
    std::iota(out.begin(), out.end(), std::size_t{0});
  } else if (a.top) {
    // The K poses of highest epsilon in every valid voxel (ties: lower index first).
    for (std::size_t v = 0; v < m.voxel_count.size(); ++v) {
      std::vector<std::size_t> vox(m.voxel_count[v]);
      std::iota(vox.begin(), vox.end(), static_cast<std::size_t>(m.voxel_first[v]));
      std::sort(vox.begin(), vox.end(), byEpsilon);
      vox.resize(std::min<std::size_t>(vox.size(), static_cast<std::size_t>(*a.top)));
      out.insert(out.end(), vox.begin(), vox.end());
    }
  } else {
    // The K poses of highest epsilon in the whole map.
    out.resize(n);
    std::iota(out.begin(), out.end(), std::size_t{0});
    std::sort(out.begin(), out.end(), byEpsilon);
    out.resize(std::min<std::size_t>(n, static_cast<std::size_t>(*a.top_global)));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<double> parseMu(const std::string& text) {
  const std::size_t count = splitList(text).size();
  std::vector<double> mu = parseNumberList(text, "--mu", count, "expected friction coefficients m1,m2,..");
  for (std::size_t i = 0; i < mu.size(); ++i) {
    if (!(mu[i] > 0.0) || !std::isfinite(mu[i])) throw InputError("--mu = " + text + ": every value must be > 0");
    for (std::size_t j = 0; j < i; ++j) {
      if (mu[j] == mu[i]) throw InputError("--mu = " + text + ": " + numberText(mu[i]) + " is given twice");
    }
  }
  if (mu.size() > 64) throw InputError("--mu = " + text + ": at most 64 values");
  return mu;
}

map::PhysicsPoseResult toRecord(std::size_t pose, const physics::GraspCheckResult& r) {
  map::PhysicsPoseResult p;
  p.pose = static_cast<std::uint32_t>(pose);
  p.pass = r.pass;
  p.failure = static_cast<std::uint8_t>(r.failure);
  p.failure_direction = static_cast<std::int8_t>(r.failure_direction);
  p.simulated = r.simulated;
  p.torque_tested = r.torque_tested;
  p.torque_pass = r.torque_pass;
  p.torque_failure = static_cast<std::uint8_t>(r.torque_failure);
  p.torque_failure_direction = static_cast<std::int8_t>(r.torque_failure_direction);
  p.contacts = static_cast<std::uint16_t>(std::min(r.contacts_closed, 65535));
  p.penetration_start = static_cast<float>(r.penetration_start);
  p.penetration_goal = static_cast<float>(r.penetration_goal);
  p.closing_displacement = static_cast<float>(r.closing_displacement);
  p.closing_rotation = static_cast<float>(r.closing_rotation);
  p.closing_settle_time = static_cast<float>(r.closing_settle_time);
  for (std::size_t d = 0; d < 6; ++d) {
    p.displacement[d] = static_cast<float>(r.pushes[d].max_displacement);
    p.rotation[d] = static_cast<float>(r.pushes[d].max_rotation);
    p.settle_time[d] = static_cast<float>(r.pushes[d].settle_time);
    p.torque_displacement[d] = static_cast<float>(r.torques[d].max_displacement);
    p.torque_rotation[d] = static_cast<float>(r.torques[d].max_rotation);
  }
  return p;
}

/// Progress on stderr (a terminal only): poses done, rate and ETA, at most every 200 ms.
std::function<void(std::size_t, std::size_t)> progressLine(bool show, const std::string& label) {
  if (!show) return {};
  const auto start = Clock::now();
  return [start, label, last = Clock::time_point{}](std::size_t done, std::size_t total) mutable {
    const auto now = Clock::now();
    if (done != total && now - last < std::chrono::milliseconds(200)) return;
    last = now;
    const double s = std::chrono::duration<double>(now - start).count();
    const double rate = s > 0 ? static_cast<double>(done) / s : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
    std::fprintf(stderr, "\r%sposes %zu/%zu (%.0f%%)  %.2f poses/s  ETA %.0f s   ", label.c_str(), done, total,
                 total ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0, rate, eta);
    if (done == total) std::fprintf(stderr, "\n");
  };
}

int runPhysics(const PhysicsArgs& a) {
  const int selectors = (a.pose ? 1 : 0) + (a.poses.empty() ? 0 : 1) + (a.top ? 1 : 0) + (a.top_global ? 1 : 0) + (a.all ? 1 : 0);
  if (selectors != 1) throw InputError("physics: give exactly one of --pose N, --poses i,j,.., --top K, --top-global K or --all");
  physics::PhysicsOptions opt;
  opt.density = a.density;
  opt.decomposition.resolution = a.resolution;
  opt.squeeze_force = a.squeeze_force;
  opt.approach = a.approach;
  opt.open_start = a.open_start;
  opt.torque_test = a.torque;
  opt.validate();  // physics.density = ...: must be > 0, before any file is read
  std::vector<double> mu_list;
  if (!a.mu.empty()) mu_list = parseMu(a.mu);
  if (a.threads < 0) throw InputError("--threads = " + std::to_string(a.threads) + ": must be >= 0 (0: all cores)");
  const int threads = a.threads > 0 ? static_cast<int>(a.threads) : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if ((!a.mjcf.empty() || !a.trajectory.empty()) && !a.pose) {
    throw InputError(std::string(!a.mjcf.empty() ? "--mjcf" : "--trajectory") + ": writes the scene of one pose: give --pose N");
  }
  if (!a.trajectory.empty() && mu_list.size() > 1) throw InputError("--trajectory: one friction value only (--mu has several)");
  std::vector<std::string> outputs;
  for (const std::string* p : {&a.output, &a.csv, &a.mjcf, &a.trajectory}) {
    if (p->empty()) continue;
    checkOutputFile(*p);
    for (const std::string& q : outputs) {
      if (sameOutputPath(q, *p)) throw InputError(*p + ": given as two outputs");
    }
    outputs.push_back(*p);
  }

  const std::string map_bytes = readFile(a.map);
  const std::string map_hash = map::xxh3Hex(map_bytes);
  const map::GraspMap m = map::parseMap(map_bytes, a.map);
  const std::vector<std::size_t> selected = selectPoses(a, m);
  if (mu_list.empty()) {
    const std::string mu = provenanceValue(m, "generate.mu");
    mu_list.push_back(mu.empty() ? opt.mu : std::stod(mu));
  }

  // The object and hand the map was generated from (xxh3 of the files as recorded in the provenance).
  const std::string object_bytes = readFile(a.object, io::LoadLimits{}.max_file_bytes);
  const std::string object_hash = provenanceValue(m, "object.xxh3");
  if (!object_hash.empty() && map::xxh3Hex(object_bytes) != object_hash) {
    throw InputError(a.object + ": not the object of " + a.map + " (xxh3 " + map::xxh3Hex(object_bytes) + ", the map's " +
                     provenanceValue(m, "object.file") + " has " + object_hash + ")");
  }
  const std::string hand_bytes = readFile(a.hand, std::size_t{1} << 24);
  const std::string hand_hash = provenanceValue(m, "hand.xxh3");
  if (!hand_hash.empty() && map::xxh3Hex(hand_bytes) != hand_hash) {
    throw InputError(a.hand + ": not the hand of " + a.map + " (xxh3 " + map::xxh3Hex(hand_bytes) + ", the map's " +
                     provenanceValue(m, "hand.file") + " has " + hand_hash + ")");
  }
  const hand::HandModel hand = io::parseHandYaml(hand_bytes, a.hand);
  std::vector<physics::GraspPose> grasps;
  grasps.reserve(selected.size());
  for (const std::size_t i : selected) grasps.push_back(physics::graspPoseFromMap(hand, m, i));
  object::ObjectOptions oo;
  const std::string scale = provenanceValue(m, "object.scale");
  if (!scale.empty()) oo.scale = std::stod(scale);
  const object::ObjectModel obj = io::loadObject(a.object, oo);
  for (const auto& w : obj.warnings) warn(w);
  const auto t_body = Clock::now();
  const physics::ObjectBody body = physics::makeObjectBody(obj, opt);
  const double body_seconds = since(t_body);

  // Voxel of every pose (for the report).
  std::vector<std::size_t> voxel_of(m.poses.size(), 0);
  for (std::size_t v = 0; v < m.voxel_count.size(); ++v) {
    for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) voxel_of[m.voxel_first[v] + k] = v;
  }

  const bool text = !a.json && !globals().quiet;
  const bool per_pose_lines = text && selected.size() <= 20;
  if (text) {
    std::printf("physics: %zu pose(s) of %s, object %s (%zu boxes of %s m, mass %.4g kg), push %.4g N, %d thread(s)\n",
                selected.size(), a.map.c_str(), a.object.c_str(), body.decomposition.boxes.size(),
                numberText(opt.decomposition.resolution).c_str(), body.mass, opt.force_per_kg * body.mass, threads);
  }

  map::PhysicsResults results;
  results.map_xxh3 = map_hash;
  results.map_poses = static_cast<std::uint32_t>(m.poses.size());
  results.mu = mu_list;
  results.settings = {{"tool.version", GRASPMAP_VERSION_STRING},
                      {"object.file", a.object},
                      {"object.xxh3", map::xxh3Hex(object_bytes)},
                      {"hand.xxh3", map::xxh3Hex(hand_bytes)},
                      {"physics.density", numberText(opt.density)},
                      {"physics.resolution", numberText(opt.decomposition.resolution)},
                      {"physics.approach", numberText(opt.approach)},
                      {"physics.open_start", opt.open_start ? "true" : "false"},
                      {"physics.squeeze_force", numberText(opt.squeeze_force)},
                      {"physics.kp", numberText(opt.kp)},
                      {"physics.timestep", numberText(opt.timestep)},
                      {"physics.force_per_kg", numberText(opt.force_per_kg)},
                      {"physics.push_time", numberText(opt.push_time)},
                      {"physics.max_displacement", numberText(opt.max_displacement)},
                      {"physics.max_rotation", numberText(opt.max_rotation)},
                      {"physics.torque_test", opt.torque_test ? "true" : "false"}};
  for (const std::size_t i : selected) results.poses.push_back(static_cast<std::uint32_t>(i));

  std::string csv = "pose,voxel,epsilon,ricr_samples,mu,pass,failure,failure_direction,reason,penetration_start_m,penetration_goal_m,"
                    "closing_displacement_m,closing_rotation_rad,closing_settle_s,contacts,steps";
  for (const char* d : physics::kDirectionNames) {
    csv += std::string(",displacement") + d + "_m,rotation" + d + "_rad,settle" + d + "_s";
  }
  if (opt.torque_test) {
    csv += ",torque_pass,torque_reason";
    for (const char* d : physics::kDirectionNames) csv += std::string(",torque_displacement") + d + "_m,torque_rotation" + d + "_rad";
  }
  csv += "\n";
  json::Array json_sets;
  std::string mjcf_text, trajectory_text;
  double compile_seconds = 0.0, sim_seconds = 0.0;
  long total_steps = 0;
  for (std::size_t mi = 0; mi < mu_list.size(); ++mi) {
    physics::PhysicsOptions o = opt;
    o.mu = mu_list[mi];
    const auto t_compile = Clock::now();
    const physics::Scene scene(hand, body, o);
    compile_seconds += since(t_compile);
    const auto t_sim = Clock::now();
    std::vector<physics::GraspCheckResult> rs;
    if (a.pose) {
      physics::Trajectory traj;
      rs.push_back(physics::checkGrasp(scene, grasps[0], a.trajectory.empty() ? nullptr : &traj));
      if (!a.trajectory.empty()) trajectory_text = physics::trajectoryCsv(traj);
      if (!a.mjcf.empty()) mjcf_text = physics::buildMjcf(hand, body, grasps[0], o);
    } else {
      const std::string label = mu_list.size() > 1 ? "mu " + numberText(o.mu) + ": " : "";
      rs = physics::checkGrasps(scene, grasps, threads, progressLine(text && ::isatty(2) != 0, label));
    }
    sim_seconds += since(t_sim);
    std::vector<map::PhysicsPoseResult> records;
    json::Array json_results;
    std::map<std::string, std::size_t> failures;
    std::size_t passed = 0;
    for (std::size_t k = 0; k < selected.size(); ++k) {
      const std::size_t i = selected[k];
      const physics::GraspCheckResult& r = rs[k];
      const map::PoseRecord& p = m.poses[i];
      total_steps += r.steps;
      passed += r.pass ? 1 : 0;
      if (!r.pass) ++failures[physics::toString(r.failure)];
      records.push_back(toRecord(i, r));
      std::uint64_t ricr = 0;
      for (const auto s : p.ricr_samples) ricr += s;
      std::string line = std::to_string(i) + "," + std::to_string(voxel_of[i]) + "," + g6(p.epsilon) + "," + std::to_string(ricr) + "," +
                         numberText(o.mu) + "," + (r.pass ? "1" : "0") + "," + std::to_string(static_cast<int>(r.failure)) + "," +
                         (r.failure_direction >= 0 ? physics::kDirectionNames[static_cast<std::size_t>(r.failure_direction)] : "") +
                         ",\"" + r.reason + "\"," + g6(r.penetration_start) + "," + g6(r.penetration_goal) + "," +
                         g6(r.closing_displacement) + "," + g6(r.closing_rotation) + "," + g6(r.closing_settle_time) + "," +
                         std::to_string(r.contacts_closed) + "," + std::to_string(r.steps);
      json::Array pushes;
      for (std::size_t d = 0; d < 6; ++d) {
        line += "," + g6(r.pushes[d].max_displacement) + "," + g6(r.pushes[d].max_rotation) + "," + g6(r.pushes[d].settle_time);
        pushes.push_back(json::Object{{"direction", physics::kDirectionNames[d]},
                                      {"max_displacement", r.pushes[d].max_displacement},
                                      {"max_rotation", r.pushes[d].max_rotation},
                                      {"settle_time", r.pushes[d].settle_time},
                                      {"settled", r.pushes[d].settled}});
      }
      json::Object jr{{"pose", i},
                      {"voxel", voxel_of[i]},
                      {"epsilon", static_cast<double>(p.epsilon)},
                      {"pass", r.pass},
                      {"failure", physics::toString(r.failure)},
                      {"reason", r.reason},
                      {"simulated", r.simulated},
                      {"penetration_start", r.penetration_start},
                      {"penetration_goal", r.penetration_goal},
                      {"closing_displacement", r.closing_displacement},
                      {"closing_rotation", r.closing_rotation},
                      {"closing_settle_time", r.closing_settle_time},
                      {"contacts", r.contacts_closed},
                      {"steps", r.steps},
                      {"pushes", pushes}};
      if (opt.torque_test) {
        line += std::string(",") + (r.torque_pass ? "1" : "0") + ",\"" + r.torque_reason + "\"";
        json::Array torques;
        for (std::size_t d = 0; d < 6; ++d) {
          line += "," + g6(r.torques[d].max_displacement) + "," + g6(r.torques[d].max_rotation);
          torques.push_back(json::Object{{"direction", physics::kDirectionNames[d]},
                                         {"max_displacement", r.torques[d].max_displacement},
                                         {"max_rotation", r.torques[d].max_rotation}});
        }
        jr.emplace_back("torque_pass", r.torque_pass);
        jr.emplace_back("torque_reason", r.torque_reason);
        jr.emplace_back("torques", torques);
      }
      csv += line + "\n";
      json_results.push_back(std::move(jr));
      if (per_pose_lines) {
        std::printf("pose %zu (voxel %zu, epsilon %.4g, mu %s): %s  worst %.4f m, %.2f deg  contacts %d%s%s%s\n", i, voxel_of[i],
                    static_cast<double>(p.epsilon), numberText(o.mu).c_str(), r.pass ? "PASS" : "FAIL", r.worstDisplacement(),
                    r.worstRotation() * 180.0 / M_PI, r.contacts_closed, r.reason.empty() ? "" : "  ", r.reason.c_str(),
                    !r.torque_tested ? "" : r.torque_pass ? "  torque: pass" : ("  torque: " + r.torque_reason).c_str());
      }
    }
    results.results.push_back(std::move(records));
    json::Object fj;
    for (const auto& [k, v] : failures) fj.emplace_back(k, v);
    json_sets.push_back(json::Object{{"mu", o.mu}, {"passed", passed}, {"failures", fj}, {"results", json_results}});
    if (text) {
      std::printf("mu %s: passed %zu of %zu (%.1f%%)", numberText(o.mu).c_str(), passed, selected.size(),
                  selected.empty() ? 0.0 : 100.0 * static_cast<double>(passed) / static_cast<double>(selected.size()));
      for (const auto& [k, v] : failures) std::printf("; %s %zu", k.c_str(), v);
      std::printf("\n");
    }
  }

  AtomicFileSet files;
  if (!a.output.empty()) files.add(a.output, map::serializePhysicsResults(results));
  if (!a.csv.empty()) files.add(a.csv, csv);
  if (!a.mjcf.empty()) files.add(a.mjcf, mjcf_text);
  if (!a.trajectory.empty()) files.add(a.trajectory, trajectory_text);
  files.commit();

  const double checked = static_cast<double>(selected.size() * mu_list.size());
  const double per_pose_ms = checked > 0 ? 1e3 * sim_seconds * static_cast<double>(a.pose ? 1 : threads) / checked : 0.0;
  if (a.json) {
    printJson(json::Object{{"map", a.map},
                           {"density", opt.density},
                           {"object_mass", body.mass},
                           {"boxes", body.decomposition.boxes.size()},
                           {"resolution", opt.decomposition.resolution},
                           {"push_force", opt.force_per_kg * body.mass},
                           {"poses", selected.size()},
                           {"threads", a.pose ? 1 : threads},
                           {"seconds", json::Object{{"decomposition", body_seconds},
                                                    {"compile", compile_seconds},
                                                    {"simulation", sim_seconds},
                                                    {"per_pose_thread", per_pose_ms / 1e3}}},
                           {"steps_per_pose", checked > 0 ? static_cast<double>(total_steps) / checked : 0.0},
                           {"sets", json_sets}});
  } else if (text) {
    std::printf("time: decomposition %.2f s, compile %.2f s, simulation %.2f s (%.0f ms per pose and thread, %.0f steps per pose)\n",
                body_seconds, compile_seconds, sim_seconds, per_pose_ms, checked > 0 ? static_cast<double>(total_steps) / checked : 0.0);
  }
  return kExitOk;
}

}  // namespace

void addPhysicsCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static PhysicsArgs p;
  CLI::App* pc = app.add_subcommand(
      "physics", "Stored grasps in MuJoCo: close the fingers to q_goal, push the object along +-x, +-y, +-z (docs/physics.md)");
  pc->add_option("map", p.map, "Map file (.gmap)")->required();
  pc->add_option("--object", p.object, "The object's mesh the map was generated from (xxh3 checked)")->required();
  pc->add_option("--hand", p.hand, "The hand file the map was generated from (xxh3 checked)")->required();
  pc->add_option("--pose", p.pose, "One pose index (with --mjcf and --trajectory for a replay)");
  pc->add_option("--poses", p.poses, "Pose indices i,j,..");
  pc->add_option("--top", p.top, "The K poses of highest epsilon in every valid voxel")->check(inRange("--top", 1, 1000000000));
  pc->add_option("--top-global", p.top_global, "The K poses of highest epsilon in the whole map")
      ->check(inRange("--top-global", 1, 1000000000));
  pc->add_flag("--all", p.all, "Every pose of the map");
  pc->add_option("--mu", p.mu, "Friction coefficient(s) m1,m2,.. (default: the map's generate.mu); one result set each");
  pc->add_option("--density", p.density, "Object density, kg/m^3")->capture_default_str();
  pc->add_option("--resolution", p.resolution, "Voxel edge of the object's box decomposition, m")->capture_default_str();
  pc->add_option("--squeeze-force", p.squeeze_force, "Normal force of every closing fingertip, N")->capture_default_str();
  pc->add_option("--approach", p.approach, "Pre-grasp: fingertips this far out along the contact normals, m")->capture_default_str();
  pc->add_flag("--open-start", p.open_start, "Close from the open hand instead of the pre-grasp");
  pc->add_flag("--torque", p.torque, "Also the torque test (six torques of 10 m L N m; reported, not part of pass)");
  pc->add_option("--threads", p.threads, "Worker threads (0: all cores); results identical for any count")->capture_default_str();
  addOutput(pc, p.output, "Results file (.gphys: versioned, checksummed, read by info, export and the runtime)");
  pc->add_option("--csv", p.csv, "CSV with one line per pose and friction value");
  pc->add_option("--mjcf", p.mjcf, "With --pose: the MuJoCo scene (MJCF) of that pose, keyframe 'start'");
  pc->add_option("--trajectory", p.trajectory, "With --pose: every step's object pose and joint values as CSV (replay)");
  addJsonFlag(pc, p.json);
  runners.emplace_back(pc, [] { return runPhysics(p); });
}

}  // namespace graspmap::app
