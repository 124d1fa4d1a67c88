// graspmap physics: stored grasps of a map through the MuJoCo protocol (docs/physics.md).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/progress.hpp"
#include "graspmap/core/shard.hpp"
#include "graspmap/io/hand_file.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/io/physics_report.hpp"
#include "graspmap/io/pose_selection.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/physics_results.hpp"
#include "graspmap/physics/grasp_check.hpp"
#include "graspmap/physics/results_rows.hpp"
#include "graspmap/physics/robustness.hpp"
#include "graspmap/version.hpp"
#include "mpi_support.hpp"

namespace graspmap::app {

namespace {

struct PhysicsArgs {
  std::string map, object, hand, hand_extra;
  bool allow_other_object = false;  ///< --object need not be the map's (re-check on another model)
  std::optional<double> scale;      ///< with --allow-other-object: the other object's scale to metres
  std::optional<long long> pose, top, top_global;
  std::string poses;
  bool all = false;
  std::string mu;
  double density = 500.0;
  double resolution = 0.001;
  std::string collision = "boxes";
  double squeeze_force = 10.0;
  double approach = 0.01;
  double max_approach = 0.04;
  double start_gate = 0.001;
  bool no_torque_limits = false;
  bool open_start = false;
  bool torque = false;
  bool robustness = false;  ///< also K executions from perturbed hand poses per pose
  long long robustness_trials = 8;
  double perturb_position = 0.002;  ///< m
  double perturb_angle = 3.0;       ///< deg
  unsigned long long seed = 1;
  long long threads = 0;
  std::string output, csv, mjcf, trajectory;
  std::string shard;  ///< "I/N": check the selected poses k with k % N == I (merge with physics-merge)
  bool json = false;
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// The selected pose indices (ascending, unique), validated against the map.
std::vector<std::size_t> selectPoses(const PhysicsArgs& a, const map::GraspMap& m) {
  if (a.pose) return io::posesByIndex(m, {static_cast<double>(*a.pose)}, "--pose");
  if (!a.poses.empty()) {
    const std::size_t count = splitList(a.poses).size();
    return io::posesByIndex(
        m, parseNumberList(a.poses, "--poses", count, "expected comma-separated pose indices i,j,.."), "--poses");
  }
  if (a.all) return io::allPoses(m);
  if (a.top) return io::topPosesPerVoxel(m, static_cast<std::size_t>(*a.top));
  return io::topPoses(m, static_cast<std::size_t>(*a.top_global));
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

/// Progress on stderr (a terminal only): poses done, rate and ETA (graspmap::ProgressLine).
std::function<void(std::size_t, std::size_t)> progressLine(bool show, const std::string& label) {
  if (!show) return {};
  auto line = std::make_shared<ProgressLine>("poses", label, true);
  return [line](std::size_t done, std::size_t total) { (*line)(done, total); };
}

/// The options and checks that need no file: the protocol, friction list, threads and outputs.
struct Setup {
  physics::PhysicsOptions opt;
  std::vector<double> mu;                            ///< empty: the map's generate.mu
  std::optional<physics::RobustnessOptions> robust;  ///< --robustness
  int threads = 1;
  Shard shard;  ///< --shard I/N; 0/1 when not given
};
Setup setUp(const PhysicsArgs& a) {
  const int selectors =
      (a.pose ? 1 : 0) + (a.poses.empty() ? 0 : 1) + (a.top ? 1 : 0) + (a.top_global ? 1 : 0) + (a.all ? 1 : 0);
  if (selectors != 1) {
    throw InputError("physics: give exactly one of --pose N, --poses i,j,.., --top K, --top-global K or --all");
  }
  Setup s;
  s.opt.density = a.density;
  s.opt.decomposition.resolution = a.resolution;
  s.opt.decomposition.model = physics::parseCollisionModel(a.collision, "--collision");
  s.opt.squeeze_force = a.squeeze_force;
  s.opt.approach = a.approach;
  s.opt.max_approach = a.max_approach;
  s.opt.max_penetration = a.start_gate;
  s.opt.torque_limits = !a.no_torque_limits;
  s.opt.open_start = a.open_start;
  s.opt.torque_test = a.torque;
  s.opt.validate();  // physics.density = ...: must be > 0, before any file is read
  if (a.scale && !a.allow_other_object)
    throw InputError(
        "--scale: scales another object (--allow-other-object); the map's own is scaled by its object.scale");
  if (a.scale && (!(*a.scale > 0.0) || !std::isfinite(*a.scale)))
    throw InputError("--scale = " + numberText(*a.scale) + ": must be a finite number > 0");
  if (a.robustness) {
    physics::RobustnessOptions r;
    r.trials = static_cast<int>(std::clamp<long long>(a.robustness_trials, -1, 1000));
    r.max_translation = a.perturb_position;
    r.max_rotation = a.perturb_angle * M_PI / 180.0;
    r.seed = a.seed;
    r.validate();
    s.robust = r;
  }
  if (!a.mu.empty()) s.mu = parseMu(a.mu);
  s.threads =
      a.threads > 0 ? static_cast<int>(a.threads) : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if ((!a.mjcf.empty() || !a.trajectory.empty()) && !a.pose) {
    throw InputError(std::string(!a.mjcf.empty() ? "--mjcf" : "--trajectory") +
                     ": writes the scene of one pose: give --pose N");
  }
  if (!a.shard.empty()) s.shard = parseShard(a.shard, "--shard");
  if (!a.shard.empty() && a.pose) throw InputError("--shard: splits a selection of poses; --pose checks one");
  if (!a.trajectory.empty() && s.mu.size() > 1) {
    throw InputError("--trajectory: one friction value only (--mu has several)");
  }
  std::vector<std::string> outputs;
  for (const std::string* p : {&a.output, &a.csv, &a.mjcf, &a.trajectory}) {
    if (p->empty()) continue;
    checkOutputFile(*p);
    for (const std::string& q : outputs) {
      if (sameOutputPath(q, *p)) throw InputError(*p + ": given as two outputs");
    }
    outputs.push_back(*p);
  }
  return s;
}

/// The map, the selected poses, the hand and the object body, with the files' hashes checked.
struct Inputs {
  std::string map_hash, object_hash, hand_hash;
  double object_scale = 1.0;
  bool other_object = false;  ///< --allow-other-object and --object is not the map's object
  map::GraspMap map;
  std::vector<std::size_t> selected;  ///< this shard's part of the selection
  std::size_t selected_total = 0;     ///< the whole selection (every shard)
  std::vector<std::size_t> voxel_of;  ///< voxel of every map pose
  hand::HandModel hand;
  std::vector<physics::GraspPose> grasps;
  physics::ObjectBody body;
  double body_seconds = 0.0;
};
Inputs loadInputs(const PhysicsArgs& a, Setup& s) {
  Inputs in;
  const std::string map_bytes = readFile(a.map);
  in.map_hash = map::xxh3Hex(map_bytes);
  in.map = map::parseMap(map_bytes, a.map);
  const map::GraspMap& m = in.map;
  in.selected = selectPoses(a, m);
  in.selected_total = in.selected.size();
  if (s.shard.count > 1) in.selected = io::shardOfSelection(in.selected, s.shard);
  if (s.mu.empty()) {
    const std::string mu = m.provenanceValue("generate.mu");
    s.mu.push_back(mu.empty() ? s.opt.mu : std::stod(mu));
  }
  // The object and hand the map was generated from (xxh3 of the files as recorded in the provenance).
  const std::string object_bytes = readFile(a.object, io::LoadLimits{}.max_file_bytes);
  in.object_hash = map::xxh3Hex(object_bytes);
  const std::string object_hash = m.provenanceValue("object.xxh3");
  if (a.allow_other_object && in.object_hash != object_hash) {
    in.other_object = true;
    warn(a.object + ": not the object of " + a.map + " (--allow-other-object: the map's grasps checked on it)");
  } else if (!object_hash.empty() && in.object_hash != object_hash) {
    throw InputError(a.object + ": not the object of " + a.map + " (xxh3 " + in.object_hash + ", the map's " +
                     m.provenanceValue("object.file") + " has " + object_hash + ")");
  }
  const io::HandFiles hand_files = io::readHandFiles(a.hand, handExtra(a.hand_extra));
  in.hand_hash = map::xxh3Hex(hand_files.identity());  // as generate recorded it
  const std::string hand_hash = m.provenanceValue("hand.xxh3");
  if (!hand_hash.empty() && in.hand_hash != hand_hash) {
    throw InputError(a.hand + ": not the hand of " + a.map + " (xxh3 " + in.hand_hash + ", the map's " +
                     m.provenanceValue("hand.file") + " has " + hand_hash + ")");
  }
  in.hand = io::parseHand(hand_files).model;
  in.grasps.reserve(in.selected.size());
  for (const std::size_t i : in.selected) in.grasps.push_back(physics::graspPoseFromMap(in.hand, m, i));
  object::ObjectOptions oo;
  const std::string scale = m.provenanceValue("object.scale");
  if (a.scale) {
    oo.scale = *a.scale;  // checked by setUp
  } else if (!scale.empty()) {
    oo.scale = std::stod(scale);
  }
  in.object_scale = oo.scale;
  const object::ObjectModel obj = io::loadObject(a.object, oo);
  for (const auto& w : obj.warnings) warn(w);
  const auto t_body = Clock::now();
  in.body = physics::makeObjectBody(obj, s.opt);
  in.body_seconds = since(t_body);
  in.voxel_of = io::poseVoxels(m);
  return in;
}

void printPoseLine(const Inputs& in, std::size_t i, double mu, const physics::GraspCheckResult& r) {
  const std::string torque = !r.torque_tested ? "" : r.torque_pass ? "  torque: pass" : "  torque: " + r.torque_reason;
  std::printf("pose %zu (voxel %zu, epsilon %.4g, mu %s): %s  worst %s m, %s deg  contacts %d%s%s%s\n", i,
              in.voxel_of[i], static_cast<double>(in.map.poses[i].epsilon), numberText(mu).c_str(),
              r.pass ? "PASS" : "FAIL", fixedText(r.worstDisplacement(), 4).c_str(),
              fixedText(r.worstRotation() * 180.0 / M_PI, 2).c_str(), r.contacts_closed, r.reason.empty() ? "" : "  ",
              r.reason.c_str(), torque.c_str());
}

/// What one run writes and prints.
struct Collected {
  map::PhysicsResults results;
  std::string csv, mjcf, trajectory;
  json::Array sets;
  double compile_seconds = 0.0, sim_seconds = 0.0, robust_seconds = 0.0;
  long steps = 0, robust_steps = 0;
};

/// The robustness of the selected poses at one friction value: its distribution (poses by held
/// count), mean, and the rank correlations with epsilon and s_ricr; printed as a line with `text`.
json::Object robustnessSummary(const Inputs& in, const std::vector<physics::RobustnessResult>& robust, bool text) {
  std::vector<double> fraction, eps, ricr;
  const int trials = robust.empty() ? 0 : robust.front().trials;
  std::vector<std::size_t> by_held(static_cast<std::size_t>(trials) + 1, 0);
  for (std::size_t k = 0; k < robust.size(); ++k) {
    const map::PoseRecord& p = in.map.poses[in.selected[k]];
    fraction.push_back(robust[k].fraction());
    eps.push_back(p.epsilon);
    double total = 0.0;
    for (const auto c : p.ricr_samples) total += c;
    ricr.push_back(total);
    ++by_held[static_cast<std::size_t>(robust[k].held)];
  }
  double mean = 0.0;
  for (const double f : fraction) mean += f / static_cast<double>(std::max<std::size_t>(1, fraction.size()));
  const double s_eps = io::spearman(eps, fraction), s_ricr = io::spearman(ricr, fraction);
  if (text) {
    std::printf("  robustness (%d executions each): mean %s; poses by executions held", trials,
                fixedText(mean, 3).c_str());
    for (std::size_t h = 0; h < by_held.size(); ++h) std::printf(" %zu:%zu", h, by_held[h]);
    std::printf("; spearman vs epsilon %s, vs s_ricr %s\n", fixedText(s_eps, 3).c_str(), fixedText(s_ricr, 3).c_str());
  }
  return json::Object{{"trials", trials},
                      {"mean", mean},
                      {"poses_by_held", json::Array(by_held.begin(), by_held.end())},
                      {"spearman_epsilon", s_eps},
                      {"spearman_ricr", s_ricr}};
}

/// Progress on a terminal, without --json or --quiet; under mpirun rank 0's part only.
bool showProgress(const PhysicsArgs& a) {
  return !a.json && !globals().quiet && Mpi::instance().rank() == 0 && ::isatty(2) != 0;
}

/// Every selected pose at friction `mu`: the results set, CSV lines, JSON and per-pose lines.
void runFriction(const PhysicsArgs& a, const Setup& s, const Inputs& in, double mu, bool text, Collected& c) {
  physics::PhysicsOptions o = s.opt;
  o.mu = mu;
  const auto t_compile = Clock::now();
  const physics::Scene scene(in.hand, in.body, o);
  c.compile_seconds += since(t_compile);
  const auto t_sim = Clock::now();
  std::vector<physics::GraspCheckResult> rs;
  if (a.pose) {
    physics::Trajectory traj;
    rs.push_back(physics::checkGrasp(scene, in.grasps[0], a.trajectory.empty() ? nullptr : &traj));
    if (!a.trajectory.empty()) c.trajectory = physics::trajectoryCsv(traj);
    if (!a.mjcf.empty()) c.mjcf = physics::buildMjcf(in.hand, in.body, in.grasps[0], o, rs[0].pregrasp);
  } else {
    const std::string label = s.mu.size() > 1 ? "mu " + numberText(mu) + ": " : "";
    rs = physics::checkGrasps(scene, in.grasps, s.threads, progressLine(showProgress(a), label));
  }
  c.sim_seconds += since(t_sim);
  std::vector<physics::RobustnessResult> robust;
  if (s.robust) {
    const auto t_robust = Clock::now();
    const std::string label = (s.mu.size() > 1 ? "mu " + numberText(mu) + " " : "") + "robustness: ";
    robust = physics::checkRobustness(scene, in.grasps, in.selected, *s.robust, s.threads,
                                      progressLine(showProgress(a), label));
    c.robust_seconds += since(t_robust);
    for (const auto& r : robust) c.robust_steps += r.steps;
  }
  const auto robustOf = [&](std::size_t k) { return robust.empty() ? nullptr : &robust[k]; };
  std::vector<map::PhysicsPoseResult> records;
  json::Array json_results;
  std::map<std::string, std::size_t> failures;
  std::size_t passed = 0;
  for (std::size_t k = 0; k < in.selected.size(); ++k) {
    const physics::GraspCheckResult& r = rs[k];
    c.steps += r.steps;
    passed += r.pass ? 1 : 0;
    if (!r.pass) ++failures[physics::toString(r.failure)];
    records.push_back(physics::physicsRecord(in.selected[k], r, robustOf(k)));
    const physics::PoseRow row = physics::poseRow(in.map, in.voxel_of, in.selected[k], mu);
    c.csv += physics::physicsCsvRow(row, r, o.torque_test, robustOf(k));
    json_results.push_back(physics::physicsJsonRow(row, r, o.torque_test, robustOf(k)));
    if (text && in.selected.size() <= 20) printPoseLine(in, in.selected[k], mu, r);
  }
  c.results.results.push_back(std::move(records));
  json::Object fj;
  for (const auto& [k, v] : failures) fj.emplace_back(k, v);
  if (text) {
    const double n = static_cast<double>(in.selected.size());
    std::printf("mu %s: passed %zu of %zu (%s%%)", numberText(mu).c_str(), passed, in.selected.size(),
                fixedText(n > 0 ? 100.0 * static_cast<double>(passed) / n : 0.0, 1).c_str());
    for (const auto& [k, v] : failures) std::printf("; %s %zu", k.c_str(), v);
    std::printf("\n");
  }
  json::Object set{{"mu", mu}, {"passed", passed}, {"failures", fj}};
  if (s.robust) set.emplace_back("robustness", robustnessSummary(in, robust, text));
  set.emplace_back("results", json_results);
  c.sets.push_back(set);
}

/// The torque limits applied: "hand file" (some joint has one), "none in the hand file", "off".
std::string torqueLimitsSetting(const hand::HandModel& hand, const physics::PhysicsOptions& o) {
  if (!o.torque_limits) return "off";
  for (const hand::Finger& f : hand.fingers) {
    for (const hand::Joint& j : f.joints) {
      if (j.torque_limit > 0.0) return "hand file";
    }
  }
  return "none in the hand file";
}

/// Under mpirun (more than one rank): rank r checks shard r/N of the selection; rank 0 gathers the
/// ranks' results and CSV lines, merges them into the single run's bytes (mergePhysicsShards; CSV
/// lines in friction, then pose order) and writes the outputs; the summary is the merged results'
/// (io::summarizePhysics), as `info --physics` prints it.
int finishRanks(const PhysicsArgs& a, const Setup& s, const Inputs& in, const Collected& c) {
  const Mpi& mpi = Mpi::instance();
  const std::vector<std::string> bytes = mpi.gather(map::serializePhysicsResults(c.results));
  const std::string header = c.csv.substr(0, c.csv.find('\n') + 1);
  const std::vector<std::string> csvs = mpi.gather(c.csv.substr(header.size()));
  if (mpi.rank() != 0) return kExitOk;
  std::vector<map::PhysicsResults> shards;
  std::vector<std::string> names;
  std::vector<std::tuple<std::size_t, std::uint32_t, std::string>> lines;  // friction index, pose, line
  for (std::size_t r = 0; r < bytes.size(); ++r) {
    names.push_back("MPI rank " + std::to_string(r));
    shards.push_back(map::parsePhysicsResults(bytes[r], names.back()));
    const std::vector<std::uint32_t>& poses = shards.back().poses;
    std::size_t at = 0, k = 0;
    for (std::size_t end = csvs[r].find('\n'); end != std::string::npos; end = csvs[r].find('\n', at), ++k) {
      lines.emplace_back(k / poses.size(), poses[k % poses.size()], csvs[r].substr(at, end + 1 - at));
      at = end + 1;
    }
  }
  const map::PhysicsResults merged = map::mergePhysicsShards(shards, names);
  std::sort(lines.begin(), lines.end());
  std::string csv = header;
  for (const auto& l : lines) csv += std::get<2>(l);
  AtomicFileSet files;
  if (!a.output.empty()) files.add(a.output, map::serializePhysicsResults(merged));
  if (!a.csv.empty()) files.add(a.csv, csv);
  files.commit();
  json::Array sets;
  for (std::size_t m = 0; m < merged.mu.size(); ++m) {
    const io::PhysicsSummary summary = io::summarizePhysics(in.map, merged, m);
    if (a.json) {
      sets.push_back(io::physicsSummaryJson(summary));
    } else {
      std::printf("%s", io::physicsSummaryText(summary).c_str());
    }
  }
  if (a.json) {
    printJson(
        json::Object{{"map", a.map},
                     {"ranks", mpi.size()},
                     {"threads_per_rank", s.threads},
                     {"poses", merged.poses.size()},
                     {"collision", physics::collisionModelName(s.opt.decomposition.model)},
                     {"rank0_seconds", json::Object{{"simulation", c.sim_seconds}, {"robustness", c.robust_seconds}}},
                     {"sets", sets}});
  } else {
    std::printf("time (rank 0 of %d): simulation %s s, robustness %s s\n", mpi.size(),
                fixedText(c.sim_seconds, 2).c_str(), fixedText(c.robust_seconds, 2).c_str());
  }
  return kExitOk;
}

int runPhysics(const PhysicsArgs& a) {
  Setup s = setUp(a);
  const Mpi& mpi = Mpi::instance();
  const bool ranks = mpi.size() > 1;
  if (ranks) {
    if (!a.shard.empty()) throw InputError("--shard and mpirun do not combine: MPI ranks already split the work");
    if (a.pose) throw InputError("mpirun: --pose checks one pose; run it without mpirun");
    s.shard = {static_cast<std::size_t>(mpi.rank()), static_cast<std::size_t>(mpi.size())};
  }
  const Inputs in = loadInputs(a, s);
  const physics::PhysicsOptions& opt = s.opt;
  // The summary the user asked for (--quiet hides the progress only); under mpirun rank 0 prints the
  // merged run's.
  const bool text = !a.json && !ranks;
  if (!a.json && mpi.rank() == 0) {
    std::printf(
        "physics: %zu pose(s) of %s, object %s (%zu boxes and %zu convex pieces of %s m, mass %.4g kg), push %.4g N, "
        "%d thread(s)\n",
        ranks ? in.selected_total : in.selected.size(), a.map.c_str(), terminalText(a.object).c_str(),
        in.body.decomposition.boxes.size(), in.body.decomposition.pieces.size(),
        numberText(opt.decomposition.resolution).c_str(), in.body.mass, opt.force_per_kg * in.body.mass, s.threads);
  }
  Collected c;
  map::PhysicsResults& results = c.results;
  results.map_xxh3 = in.map_hash;
  results.map_poses = static_cast<std::uint32_t>(in.map.poses.size());
  results.mu = s.mu;
  results.settings = {{"tool.version", GRASPMAP_VERSION_STRING},
                      {"object.file", a.object},
                      {"object.xxh3", in.object_hash},
                      {"object.scale", numberText(in.object_scale)},
                      {"hand.xxh3", in.hand_hash},
                      {"object.mass", numberText(in.body.mass)},
                      {"physics.density", numberText(opt.density)},
                      {"physics.resolution", numberText(opt.decomposition.resolution)},
                      {"physics.collision", physics::collisionModelName(opt.decomposition.model)},
                      {"physics.approach", numberText(opt.approach)},
                      {"physics.approach_step", numberText(opt.approach_step)},
                      {"physics.max_approach", numberText(opt.max_approach)},
                      {"physics.opening_step", numberText(opt.opening_step)},
                      {"physics.start_gate", numberText(opt.max_penetration)},
                      {"physics.torque_limits", torqueLimitsSetting(in.hand, opt)},
                      {"physics.open_start", opt.open_start ? "true" : "false"},
                      {"physics.squeeze_force", numberText(opt.squeeze_force)},
                      {"physics.kp", numberText(opt.kp)},
                      {"physics.timestep", numberText(opt.timestep)},
                      {"physics.force_per_kg", numberText(opt.force_per_kg)},
                      {"physics.push_time", numberText(opt.push_time)},
                      {"physics.max_displacement", numberText(opt.max_displacement)},
                      {"physics.max_rotation", numberText(opt.max_rotation)},
                      {"physics.torque_test", opt.torque_test ? "true" : "false"}};
  if (s.robust) {
    results.settings.emplace_back("physics.robustness_trials", std::to_string(s.robust->trials));
    results.settings.emplace_back("physics.perturb_position", numberText(s.robust->max_translation));
    results.settings.emplace_back("physics.perturb_angle_deg", numberText(a.perturb_angle));
    results.settings.emplace_back("physics.robustness_seed", std::to_string(s.robust->seed));
  }
  if (in.other_object) {  // both objects' provenance: the map's grasps re-checked on another model
    results.settings.emplace_back("physics.other_object", "true");
    results.settings.emplace_back("map.object.file", in.map.provenanceValue("object.file"));
    results.settings.emplace_back("map.object.xxh3", in.map.provenanceValue("object.xxh3"));
  }
  results.settings.emplace_back("physics.selected", std::to_string(in.selected_total));
  // Last, so that physics-merge drops it and gets the unsharded run's bytes.
  if (s.shard.count > 1) results.settings.emplace_back("physics.shard", shardText(s.shard));
  for (const std::size_t i : in.selected) results.poses.push_back(static_cast<std::uint32_t>(i));
  c.csv = physics::physicsCsvHeader(opt.torque_test, s.robust.has_value());
  std::exception_ptr failed;
  try {
    for (const double mu : s.mu) runFriction(a, s, in, mu, text, c);
  } catch (...) {
    if (!ranks) throw;
    failed = std::current_exception();
  }
  if (ranks) {  // every rank learns whether all got here before any waits in a gather
    if (!mpi.allTrue(!failed)) {
      if (failed) std::rethrow_exception(failed);
      throw InputError("physics: another MPI rank failed (its error is on its stderr); nothing written");
    }
    return finishRanks(a, s, in, c);
  }

  AtomicFileSet files;
  if (!a.output.empty()) files.add(a.output, map::serializePhysicsResults(results));
  if (!a.csv.empty()) files.add(a.csv, c.csv);
  if (!a.mjcf.empty()) files.add(a.mjcf, c.mjcf);
  if (!a.trajectory.empty()) files.add(a.trajectory, c.trajectory);
  files.commit();

  const double checked = static_cast<double>(in.selected.size() * s.mu.size());
  const int threads = a.pose ? 1 : s.threads;
  const double per_pose = checked > 0 ? c.sim_seconds * threads / checked : 0.0;
  const double steps = checked > 0 ? static_cast<double>(c.steps) / checked : 0.0;
  if (a.json) {
    printJson(json::Object{{"map", a.map},
                           {"density", opt.density},
                           {"object_mass", in.body.mass},
                           {"boxes", in.body.decomposition.boxes.size()},
                           {"convex_pieces", in.body.decomposition.pieces.size()},
                           {"collision", physics::collisionModelName(opt.decomposition.model)},
                           {"resolution", opt.decomposition.resolution},
                           {"push_force", opt.force_per_kg * in.body.mass},
                           {"poses", in.selected.size()},
                           {"threads", threads},
                           {"seconds", json::Object{{"decomposition", in.body_seconds},
                                                    {"compile", c.compile_seconds},
                                                    {"simulation", c.sim_seconds},
                                                    {"per_pose_thread", per_pose},
                                                    {"robustness", c.robust_seconds}}},
                           {"steps_per_pose", steps},
                           {"robustness_steps", c.robust_steps},
                           {"sets", c.sets}});
  } else if (text) {
    std::printf(
        "time: decomposition %s s, compile %s s, simulation %s s (%.0f ms per pose and thread, %.0f steps per "
        "pose)\n",
        fixedText(in.body_seconds, 2).c_str(), fixedText(c.compile_seconds, 2).c_str(),
        fixedText(c.sim_seconds, 2).c_str(), 1e3 * per_pose, steps);
    if (s.robust) {
      const double runs = checked * s.robust->trials;
      std::printf("time: robustness %s s (%d executions per pose, %.0f ms per execution and thread)\n",
                  fixedText(c.robust_seconds, 2).c_str(), s.robust->trials,
                  runs > 0 ? 1e3 * c.robust_seconds * s.threads / runs : 0.0);
    }
  }
  return kExitOk;
}

struct PhysicsMergeArgs {
  std::vector<std::string> shards;
  std::string out;
  bool json = false;
};

int runPhysicsMerge(const PhysicsMergeArgs& a) {
  checkOutputFile(a.out);
  std::vector<map::PhysicsResults> shards;
  for (const std::string& f : a.shards) {
    if (sameOutputPath(f, a.out)) throw InputError(a.out + ": is also an input");
    shards.push_back(map::loadPhysicsResults(f));
  }
  const map::PhysicsResults merged = map::mergePhysicsShards(shards, a.shards);
  AtomicFileSet files;
  const std::string bytes = map::serializePhysicsResults(merged);
  files.add(a.out, bytes);
  files.commit();
  if (a.json) {
    json::Array mu;
    for (const double v : merged.mu) mu.emplace_back(v);
    printJson(json::Object{{"results", a.out},
                           {"shards", json::Array(a.shards.begin(), a.shards.end())},
                           {"bytes", bytes.size()},
                           {"poses", merged.poses.size()},
                           {"mu", mu}});
  } else {
    std::printf("merged %zu shards into %s: %zu poses, %zu friction value(s)\n", shards.size(), a.out.c_str(),
                merged.poses.size(), merged.mu.size());
  }
  return kExitOk;
}

}  // namespace

void addPhysicsCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static PhysicsArgs p;
  CLI::App* pc = addCommand(app, "physics");
  pc->add_option("map", p.map, "Map file (.gmap)")->required();
  pc->add_option("--object", p.object, "The object's mesh the map was generated from (xxh3 checked)")->required();
  pc->add_flag("--allow-other-object", p.allow_other_object,
               "--object may be another model (a scan, a new mesh version): the map's grasps checked on it, both "
               "objects' provenance in the results");
  pc->add_option("--scale", p.scale,
                 "With --allow-other-object: the other object's scale to metres (default: the map's)");
  addHandOption(pc, p.hand, p.hand_extra, "The hand file the map was generated from (xxh3 checked)")->required();
  pc->add_option("--pose", p.pose, "One pose index (with --mjcf and --trajectory for a replay)");
  pc->add_option("--poses", p.poses, "Pose indices i,j,..");
  pc->add_option("--top", p.top, "The K poses of highest epsilon in every valid voxel")
      ->check(inRange("--top", 1, 1000000000));
  pc->add_option("--top-global", p.top_global, "The K poses of highest epsilon in the whole map")
      ->check(inRange("--top-global", 1, 1000000000));
  pc->add_flag("--all", p.all, "Every pose of the map");
  pc->add_option("--mu", p.mu,
                 "Friction coefficient(s) m1,m2,.. (default: the map's generate.mu); one result set each");
  pc->add_option("--density", p.density, "Object density, kg/m^3")->capture_default_str();
  pc->add_option("--collision", p.collision,
                 "The object as the engine sees it: boxes (exact union of the voxels, the reference) or convex "
                 "(convex pieces within the same bound; docs/physics.md)")
      ->capture_default_str();
  pc->add_option("--resolution", p.resolution, "Voxel edge of the object's box decomposition, m")
      ->capture_default_str();
  pc->add_option("--squeeze-force", p.squeeze_force, "Normal force of every closing fingertip, N")
      ->capture_default_str();
  pc->add_option("--approach", p.approach, "Pre-grasp: fingertips this far out along the contact normals, m")
      ->capture_default_str();
  pc->add_option("--max-approach", p.max_approach,
                 "Pre-grasp: back off at most this far (5 mm steps) until the fingers clear the object, m")
      ->capture_default_str();
  pc->add_option("--start-gate", p.start_gate, "Deepest hand-object penetration allowed at q_goal and the start, m")
      ->capture_default_str();
  pc->add_flag("--no-torque-limits", p.no_torque_limits, "Servos without the hand file's joint torque limits");
  pc->add_flag("--open-start", p.open_start, "Close from the open hand instead of the pre-grasp");
  pc->add_flag("--torque", p.torque, "Also the torque test (six torques of 10 m L N m; reported, not part of pass)");
  CLI::Option* robust = pc->add_flag(
      "--robustness", p.robustness,
      "Also K executions of every selected pose from perturbed hand poses: the fraction that holds (docs/physics.md)");
  pc->add_option("--robustness-trials", p.robustness_trials, "K, executions per pose (1 to 255)")
      ->needs(robust)
      ->capture_default_str();
  pc->add_option("--perturb-position", p.perturb_position,
                 "Largest hand translation of an execution, m (uniform in the ball)")
      ->needs(robust)
      ->capture_default_str();
  pc->add_option("--perturb-angle", p.perturb_angle, "Largest hand rotation about the TCP, deg")
      ->needs(robust)
      ->capture_default_str();
  pc->add_option("--seed", p.seed, "Seed of the perturbations (each depends on seed, pose and trial only)")
      ->needs(robust)
      ->capture_default_str();
  pc->add_option("--threads", p.threads, "Worker threads (0: all cores); results identical for any count")
      ->check(inRange("--threads", 0, 1024))
      ->capture_default_str();
  addOutput(pc, p.output, "Results file (.gphys: versioned, checksummed, read by info, export and the runtime)");
  pc->add_option("--csv", p.csv, "CSV with one line per pose and friction value");
  pc->add_option("--mjcf", p.mjcf, "With --pose: the MuJoCo scene (MJCF) of that pose, keyframe 'start'");
  pc->add_option("--trajectory", p.trajectory,
                 "With --pose: every step's object pose and joint values as CSV (replay)");
  pc->add_option("--shard", p.shard,
                 "Check only part I of N of the selection (its poses k with k % N == I); physics-merge joins them");
  addJsonFlag(pc, p.json);
  runners.emplace_back(pc, [] { return runPhysics(p); });

  static PhysicsMergeArgs mg;
  CLI::App* mc = addCommand(app, "physics-merge");
  mc->add_option("shards", mg.shards, "Shard results files (.gphys, any order)")->required();
  addOutput(mc, mg.out, "Output results file (.gphys)")->required();
  addJsonFlag(mc, mg.json, "What was written as JSON: results path, shards, bytes, poses, friction values");
  runners.emplace_back(mc, [] { return runPhysicsMerge(mg); });
}

}  // namespace graspmap::app
