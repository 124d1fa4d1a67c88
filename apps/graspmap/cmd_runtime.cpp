// graspmap replay | study
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/io/replay_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/sim/script.hpp"

namespace graspmap::app {

namespace {

struct ReplayArgs {
  std::string map, script, out;
  bool json = false;
};

fixture::FixtureConfig zonesFor(const map::GraspMap& m, const std::optional<double>& d1,
                                const std::optional<double>& d2, const std::optional<double>& d3) {
  fixture::FixtureConfig c = fixture::defaultsFromMap(m, d3.value_or(0.12));
  if (d1) c.d1 = *d1;
  if (d2) c.d2 = *d2;
  c.validate();
  return c;
}

json::Value metricsJson(const sim::Metrics& m) {
  return json::Object{
      {"success", m.success},
      {"time_to_complete", m.time_to_complete},
      {"path_length", m.path_length},
      {"triggered_at", m.triggered_at < 0 ? json::Value(nullptr) : json::Value(m.triggered_at)},
      {"epsilon", m.epsilon},
      {"target_pose", m.target_pose},
      {"grasp_closed_at", m.grasp_closed_at < 0 ? json::Value(nullptr) : json::Value(m.grasp_closed_at)},
      {"q_goal",
       [&] {
         json::Array a;
         for (float q : m.q_goal) a.emplace_back(static_cast<double>(q));
         return a;
       }()},
      {"collisions", static_cast<long long>(m.collisions)},
      {"first_contact_time", m.first_contact_time < 0 ? json::Value(nullptr) : json::Value(m.first_contact_time)},
      {"failure", m.failure.empty() ? json::Value(nullptr) : json::Value(m.failure)}};
}

int runReplay(const ReplayArgs& a) {
  const map::GraspMap m = map::loadMap(a.map);
  const sim::ReplayScript s = io::parseReplayScript(readFile(a.script, 1 << 20), a.script);
  sim::SimConfig cfg;
  cfg.condition = s.condition;
  cfg.mapping = s.mapping;
  cfg.time_limit = s.time_limit;
  cfg.fixture = zonesFor(m, s.d1, s.d2, s.d3);
  const std::filesystem::path dir(a.out);
  const std::string csv_path = (dir / "trajectory.csv").string(), svg_path = (dir / "trajectory.svg").string(),
                    metrics_path = (dir / "metrics.json").string();
  prepareOutputDirectory(a.out);
  for (const auto& p : {csv_path, svg_path, metrics_path}) checkOutputFile(p);
  const sim::Operator op = s.op ? sim::makeOperator(*s.op, m.object.center_of_mass) : sim::scriptedOperator(s);
  std::vector<sim::StepRecord> trace;
  const sim::Metrics r = sim::simulate(m, cfg, s.start_position, s.start_orientation, op, &trace);
  AtomicFileSet files;  // the three files together or none
  files.add(csv_path, io::trajectoryCsv(trace));
  Eigen::Vector3d target;
  const bool has_target = r.target_pose >= 0;
  if (has_target) target = m.poseTcp(static_cast<std::size_t>(r.target_pose));  // the SVG shows TCPs
  files.add(svg_path, io::trajectorySvg(trace, m.object.center_of_mass, cfg.fixture, has_target ? &target : nullptr));
  const json::Value mj = metricsJson(r);
  files.add(metrics_path, mj.dump(2) + "\n");
  files.commit();
  if (a.json) {
    printJson(mj);
  } else if (!globals().quiet) {
    std::printf(
        "%s in %.3f s, path %.3f m, %lld blocked steps%s; wrote %s/{trajectory.csv,trajectory.svg,metrics.json}\n",
        r.success ? "success" : "failure", r.time_to_complete, r.path_length, static_cast<long long>(r.collisions),
        r.failure.empty() ? "" : (" (" + r.failure + ")").c_str(), a.out.c_str());
  }
  return kExitOk;
}

struct StudyArgs {
  std::string map;
  std::optional<std::string> out;
  int participants = 18;
  int repetitions = 4;
  std::uint64_t seed = 1;
  bool json = false;
};

struct Cell {
  std::vector<double> ttc, path, success;   // per participant means
  std::vector<double> collisions, contact;  // blocked steps per trial; % of trials stopped at contact
  double first_contact_sum = 0.0;           // over all trials with contact (s)
  int first_contact_n = 0;
};

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}
double sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

int runStudy(const StudyArgs& a) {
  if (a.participants < 1 || a.participants > 1000)
    throw InputError("--participants = " + std::to_string(a.participants) + ": must be in [1, 1000]");
  if (a.repetitions < 1 || a.repetitions > 100)
    throw InputError("--repetitions = " + std::to_string(a.repetitions) + ": must be in [1, 100]");
  const std::string csv_path = (std::filesystem::path(a.out.value_or("")) / "study.csv").string(),
                    json_path = (std::filesystem::path(a.out.value_or("")) / "study.json").string();
  if (a.out) {
    prepareOutputDirectory(*a.out);
    checkOutputFile(csv_path);
    checkOutputFile(json_path);
  }
  const map::GraspMap m = map::loadMap(a.map);
  const Eigen::Vector3d c = m.object.center_of_mass;
  const sim::HandObjectCollision collision(m, sim::SimConfig{}.collision_tolerance);  // shared by all trials
  // Placements of the TCP at 0.3 m: easy straight ahead of the hand (z_hand = -x), medium in the same
  // horizontal plane 60 deg to the side, difficult 60 deg to the side and 0.12 m higher.
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()));  // z_hand -> -x
  const Eigen::Vector3d dirs[3] = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(std::cos(M_PI / 3), std::sin(M_PI / 3), 0),
                                   Eigen::Vector3d(std::cos(M_PI / 3), std::sin(M_PI / 3), 0.4).normalized()};
  const sim::Condition conds[3] = {sim::Condition::Manual, sim::Condition::TriggerWhenNear,
                                   sim::Condition::TriggerWhenFar};
  const sim::Mapping maps[2] = {sim::Mapping::Undistorted, sim::Mapping::Distorted};
  Cell cells[2][3];
  SplitMix64 prng(a.seed);
  for (int pi = 0; pi < a.participants; ++pi) {
    // Each simulated participant: own speed, reaction delay and noise around the calibrated model.
    sim::OperatorModel base;
    base.v_max = 0.0272 * std::exp(0.15 * prng.normal());  // calibrated: manual, undistorted -> 8.8 s (docs/runtime.md)
    base.delay = std::max(0.1, 0.3 + 0.05 * prng.normal());
    base.noise = std::max(0.0, 0.3 + 0.05 * prng.normal());
    for (int mi = 0; mi < 2; ++mi)
      for (int ci = 0; ci < 3; ++ci) {
        double ttc = 0, path = 0, succ = 0, blocked = 0, contact = 0;
        int n = 0;
        for (int placement = 0; placement < 3; ++placement)
          for (int rep = 0; rep < a.repetitions; ++rep) {
            sim::OperatorModel om = base;
            om.seed = prng.next();
            sim::SimConfig cfg;
            cfg.condition = conds[ci];
            cfg.mapping = maps[mi];
            cfg.fixture = zonesFor(m, 0.10, 0.03, 0.12);  // the study's zones
            const sim::Metrics r =
                sim::simulate(m, cfg, c + 0.3 * dirs[placement], q0, sim::makeOperator(om, c), nullptr, &collision);
            blocked += static_cast<double>(r.collisions);
            if (r.first_contact_time >= 0) {
              contact += 1;
              cells[mi][ci].first_contact_sum += r.first_contact_time;
              ++cells[mi][ci].first_contact_n;
            }
            ttc += r.time_to_complete;
            path += r.path_length;
            succ += r.success ? 1 : 0;
            ++n;
          }
        cells[mi][ci].ttc.push_back(ttc / n);
        cells[mi][ci].path.push_back(path / n);
        cells[mi][ci].success.push_back(100.0 * succ / n);
        cells[mi][ci].collisions.push_back(blocked / n);
        cells[mi][ci].contact.push_back(100.0 * contact / n);
      }
  }
  const char* names[3] = {"Manual", "Trigger-when-near", "Trigger-when-far"};
  const double paper[3][6] = {
      {8.8, 7.9, 6.7, 9.4, 7.9, 7.7}, {0.8, 0.7, 0.6, 0.9, 0.7, 0.6}, {99.1, 97.2, 97.2, 100, 94.4, 94.4}};
  std::string csv = "measure,mapping,condition,mean,sd,paper_mean\n";
  json::Array rows;
  auto cellText = [](const std::vector<double>& v, const char* f) {
    char b[64];
    std::snprintf(b, sizeof b, f, mean(v), sd(v));
    return std::string(b);
  };
  // With --json, stdout is the JSON document alone: the human table goes to stderr.
  std::FILE* table = a.json ? stderr : stdout;
  std::fprintf(table, "%-28s | %-13s %-18s %-17s | %-13s %-18s %-17s\n", "", "Undistorted", "", "", "Distorted", "", "");
  std::fprintf(table, "%-28s | %-13s %-18s %-17s | %-13s %-18s %-17s\n", "", names[0], names[1], names[2], names[0], names[1],
              names[2]);
  const char* measures[3] = {"Time to Complete, TTC [s]", "Translational Movement [m]", "Task Success Rate [%]"};
  for (int r = 0; r < 3; ++r) {
    std::fprintf(table, "%-28s |", measures[r]);
    for (int mi = 0; mi < 2; ++mi) {
      for (int ci = 0; ci < 3; ++ci) {
        const auto& v = r == 0 ? cells[mi][ci].ttc : r == 1 ? cells[mi][ci].path : cells[mi][ci].success;
        const std::string t = cellText(v, r == 1 ? "%.2f (%.2f)" : "%.1f (%.1f)");
        std::fprintf(table, " %-*s", ci == 0 ? 13 : ci == 1 ? 18 : 17, t.c_str());
        char line[256];
        std::snprintf(line, sizeof line, "%s,%s,%s,%.6g,%.6g,%.6g\n", measures[r], sim::toString(maps[mi]), names[ci],
                      mean(v), sd(v), paper[r][mi * 3 + ci]);
        csv += line;
        rows.emplace_back(json::Object{{"measure", measures[r]},
                                       {"mapping", sim::toString(maps[mi])},
                                       {"condition", names[ci]},
                                       {"mean", mean(v)},
                                       {"sd", sd(v)},
                                       {"paper_mean", paper[r][mi * 3 + ci]}});
      }
      if (mi == 0) std::fprintf(table, " |");
    }
    std::fprintf(table, "\n");
  }
  // Contact with the object (not in the paper's table): blocked steps per trial, trials stopped at
  // contact, mean time of the first contact over the trials that had one.
  const char* contact_measures[3] = {"Blocked steps per trial", "Trials with contact [%]", "First contact time [s]"};
  for (int r = 0; r < 3; ++r) {
    std::fprintf(table, "%-28s |", contact_measures[r]);
    for (int mi = 0; mi < 2; ++mi) {
      for (int ci = 0; ci < 3; ++ci) {
        const Cell& cell = cells[mi][ci];
        std::string t;
        double mv = 0, sv = 0;
        if (r < 2) {
          const auto& v = r == 0 ? cell.collisions : cell.contact;
          mv = mean(v);
          sv = sd(v);
          t = cellText(v, "%.1f (%.1f)");
        } else {
          mv = cell.first_contact_n ? cell.first_contact_sum / cell.first_contact_n : -1.0;
          char b[32];
          std::snprintf(b, sizeof b, cell.first_contact_n ? "%.2f" : "-", mv);
          t = b;
        }
        std::fprintf(table, " %-*s", ci == 0 ? 13 : ci == 1 ? 18 : 17, t.c_str());
        char line[256];
        std::snprintf(line, sizeof line, "%s,%s,%s,%.6g,%.6g,\n", contact_measures[r], sim::toString(maps[mi]),
                      names[ci], mv, sv);
        csv += line;
        rows.emplace_back(
            json::Object{{"measure", contact_measures[r]},
                         {"mapping", sim::toString(maps[mi])},
                         {"condition", names[ci]},
                         {"mean", r == 2 && !cell.first_contact_n ? json::Value(nullptr) : json::Value(mv)},
                         {"sd", sv},
                         {"paper_mean", nullptr}});
      }
      if (mi == 0) std::fprintf(table, " |");
    }
    std::fprintf(table, "\n");
  }
  const json::Value summary = json::Object{{"map", a.map},
                                           {"participants", a.participants},
                                           {"repetitions", a.repetitions},
                                           {"seed", static_cast<long long>(a.seed)},
                                           {"rows", rows}};
  if (a.out) {
    AtomicFileSet files;  // both or neither
    files.add(csv_path, csv);
    files.add(json_path, summary.dump(2) + "\n");
    files.commit();
  }
  if (a.json) printJson(summary);
  return kExitOk;
}

}  // namespace

void addRuntimeCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static ReplayArgs r;
  CLI::App* rc =
      app.add_subcommand("replay", "Replay a scripted approach through the virtual fixture and the hand simulation");
  rc->add_option("--map", r.map, "Map file")->required();
  rc->add_option("--script", r.script, "Replay script (YAML, docs/runtime.md)")->required();
  rc->add_option("-o,--output", r.out, "Output directory (trajectory.csv, metrics.json, trajectory.svg)")->required();
  rc->add_flag("--json", r.json, "Print the metrics as JSON");
  runners.emplace_back(rc, [] { return runReplay(r); });

  static StudyArgs s;
  CLI::App* sc = app.add_subcommand("study", "Simulated user study in the layout of the paper's Table I");
  sc->add_option("--map", s.map, "Map of the study object")->required();
  sc->add_option("--participants", s.participants, "Simulated participants (paper: 18)");
  sc->add_option("--repetitions", s.repetitions, "Trials per placement and condition (paper: 4)");
  sc->add_option("--seed", s.seed, "Seed of the simulated participants");
  sc->add_option("-o,--output", s.out, "Directory for study.csv and study.json");
  sc->add_flag("--json", s.json, "Print the table as JSON too");
  runners.emplace_back(sc, [] { return runStudy(s); });
}

}  // namespace graspmap::app
