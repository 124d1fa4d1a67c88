// graspmap generate | info
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "mpi_support.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/generate/generate.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/io/generate_config.hpp"
#include "graspmap/io/hand_yaml.hpp"
#include "graspmap/io/map_export.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/version.hpp"

namespace graspmap::app {

namespace {

struct GenerateArgs {
  std::string object, hand, config, out;
  double scale = 1.0;
  std::optional<double> sigma, mu;
  std::optional<int> orientations, threads;
  std::string fingers;
  std::string shard;
  std::optional<double> checkpoint_seconds;
  std::string nearest = "edt";
  std::string search;
  bool json = false;
};

generate::RunControl parseShard(const std::string& text) {
  generate::RunControl rc;
  if (text.empty()) return rc;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument(text);
    std::size_t u1 = 0, u2 = 0;
    rc.shard_index = std::stoi(text.substr(0, slash), &u1);
    rc.shard_count = std::stoi(text.substr(slash + 1), &u2);
    if (u1 != slash || u2 != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw InputError("--shard = '" + text + "': expected I/N with integers 0 <= I < N");
  }
  rc.validate();
  return rc;
}


/// One generate job; returns its JSON summary. `skip_complete`: when the output already holds a
/// complete map of the same inputs, nothing is generated and the summary says "skipped".
json::Object generateJob(const GenerateArgs& a, bool show_progress, bool skip_complete) {
  io::GenerateConfig cfg;
  std::string config_bytes;
  if (!a.config.empty()) {
    config_bytes = readFile(a.config, 1 << 20);
    io::parseGenerateConfig(config_bytes, a.config, cfg);
  }
  auto& o = cfg.options;
  if (a.sigma) o.sigma = *a.sigma;
  if (a.mu) o.mu = *a.mu;
  if (a.orientations) o.orientations = *a.orientations;
  if (a.threads) o.threads = *a.threads;
  if (!a.fingers.empty()) o.fingers = splitList(a.fingers);
  if (!a.search.empty()) o.search = generate::parseSearchMode(a.search, "--search");
  o.validate();
  generate::RunControl rc = parseShard(a.shard);
  const Mpi& mpi = Mpi::instance();
  if (mpi.size() > 1) {
    if (!a.shard.empty()) throw InputError("--shard and mpirun do not combine: MPI ranks already split the work");
    rc.shard_index = mpi.rank();
    rc.shard_count = mpi.size();
  }
  rc.checkpoint_path = mpi.size() > 1 ? a.out + ".ckpt-rank" + std::to_string(mpi.rank()) : a.out + ".ckpt";
  if (a.checkpoint_seconds) rc.checkpoint_seconds = *a.checkpoint_seconds;
  if (a.nearest != "edt" && a.nearest != "brute") throw InputError("--nearest = '" + a.nearest + "': must be edt or brute");
  rc.nearest_brute = a.nearest == "brute";
  rc.validate();
  // Check the output location before the long run.
  const std::filesystem::path out(a.out);
  if (out.has_parent_path() && !std::filesystem::is_directory(out.parent_path())) {
    throw InputError(a.out + ": the output directory does not exist");
  }
  const std::string object_bytes = readFile(a.object);
  const std::string hand_bytes = readFile(a.hand, 16 << 20);
  const hand::HandModel hand = io::parseHandYaml(hand_bytes, a.hand);
  std::ostringstream scale;
  scale << a.scale;
  const std::vector<std::pair<std::string, std::string>> extra{
      {"object.file", std::filesystem::path(a.object).filename().string()},
      {"object.xxh3", map::xxh3Hex(object_bytes)},
      {"object.scale", scale.str()},
      {"object.sample_spacing", std::to_string(cfg.sample_spacing)},  // provenance text kept as in format 2 maps
      {"hand.file", std::filesystem::path(a.hand).filename().string()},
      {"hand.xxh3", map::xxh3Hex(hand_bytes)},
      {"config.file", std::filesystem::path(a.config).filename().string()},
      {"config.xxh3", map::xxh3Hex(config_bytes)},
      {"tool.version", GRASPMAP_VERSION_STRING},
      {"format.version", std::to_string(map::kFormatVersion)}};
  if (skip_complete && std::filesystem::exists(a.out)) {
    try {
      const map::GraspMap old = map::loadMap(a.out);
      if (old.provenance == generate::generationProvenance(o, hand, extra, rc)) {
        return json::Object{{"map", a.out}, {"status", "skipped"}, {"reason", "complete map of the same inputs exists"}};
      }
    } catch (const InputError&) {
      // damaged or foreign: regenerate
    }
  }
  object::ObjectOptions oo;
  oo.scale = a.scale;
  oo.sampling.spacing = cfg.sample_spacing;
  const object::ObjectModel obj = io::loadObject(a.object, oo);
  if (mpi.rank() == 0)
    for (const auto& w : obj.warnings) warn(w);
  const auto t0 = std::chrono::steady_clock::now();
  generate::Progress progress;
  if (show_progress && mpi.rank() == 0) {
    progress = [t0, last = std::chrono::steady_clock::time_point{}](std::size_t done, std::size_t total) mutable {
      const auto now = std::chrono::steady_clock::now();
      if (done != total && now - last < std::chrono::milliseconds(200)) return;
      last = now;
      const double s = std::chrono::duration<double>(now - t0).count();
      const double rate = s > 0 ? done / s : 0.0;
      const double eta = rate > 0 ? (total - done) / rate : 0.0;
      std::fprintf(stderr, "\rvoxels %zu/%zu (%.0f%%)  %.1f voxels/s  ETA %.0f s   ", done, total,
                   total ? 100.0 * done / total : 100.0, rate, eta);
      if (done == total) std::fprintf(stderr, "\n");
    };
  }
  generate::GenerateStats st;
  map::GraspMap m = generate::generateMap(obj, hand, o, st, progress, extra, rc);
  if (mpi.size() > 1) {
    // Every rank computed its shard; rank 0 gathers them, merges and writes the one map.
    const std::vector<std::string> parts = mpi.gather(map::serializeMap(m));
    std::size_t evaluated = mpi.sum(st.poses_evaluated);
    if (mpi.rank() != 0) return json::Object{{"map", a.out}, {"status", "rank"}};
    std::vector<map::GraspMap> shards;
    std::vector<std::string> names;
    for (std::size_t r = 0; r < parts.size(); ++r) {
      names.push_back("rank " + std::to_string(r));
      shards.push_back(map::parseMap(parts[r], names.back()));
    }
    m = generate::mergeShards(shards, names);
    st.poses_evaluated = evaluated;
    st.valid_voxels = m.validVoxels();
    st.poses_valid = m.poses.size();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  map::writeMap(m, a.out);
  const double per_s = st.seconds > 0 ? st.poses_evaluated / st.seconds : 0.0;
  return json::Object{{"map", a.out},
                      {"status", "done"},
                      {"shard", a.shard.empty() ? json::Value(nullptr) : json::Value(a.shard)},
                      {"mpi_ranks", mpi.size()},
                      {"voxels", st.voxels},
                      {"voxels_near", st.voxels_near},
                      {"voxels_out_of_reach", st.voxels_out_of_reach},
                      {"valid_voxels", st.valid_voxels},
                      {"poses_evaluated", st.poses_evaluated},
                      {"poses_valid", st.poses_valid},
                      {"poses_palm_collision", st.poses_palm_collision},
                      {"poses_unreachable", st.poses_unreachable},
                      {"poses_no_force_closure", st.poses_no_fc},
                      {"poses_ik_failed", st.poses_ik_failed},
                      {"poses_link_collision", st.poses_link_collision},
                      {"samples_fingertip_blocked", st.samples_fingertip_blocked},
                      {"poses_fingers_collide", st.poses_fingers_collide},
                      {"poses_icr_failed", st.poses_icr_failed},
                      {"search_combinations", st.search_combinations},
                      {"search_pruned", st.search_pruned},
                      {"search_tested", st.search_tested},
                      {"seconds", st.seconds},
                      {"poses_evaluated_per_second", per_s}};
}

int runGenerate(const GenerateArgs& a) {
  const bool tty = !globals().quiet && !a.json && ::isatty(2);
  const json::Object summary = generateJob(a, tty, false);
  if (Mpi::instance().rank() != 0) return kExitOk;
  if (a.json) {
    printJson(summary);
  } else if (!globals().quiet) {
    const json::Value v = summary;
    std::printf("wrote %s\n%s\n", a.out.c_str(), v.dump(-1).c_str());
  }
  return kExitOk;
}

struct BatchArgs {
  std::string manifest, out_dir, hand, config, shard;
  bool json = false;
};

/// Manifest: one object per line, then optional per-object options (--scale, --sigma,
/// --orientations, --mu, --fingers); '#' starts a comment; relative paths are relative to the
/// manifest's directory.
int runBatch(const BatchArgs& b) {
  const generate::RunControl sel = parseShard(b.shard);
  const std::string text = readFile(b.manifest, 16 << 20);
  std::filesystem::create_directories(b.out_dir);
  if (!std::filesystem::is_directory(b.out_dir)) throw InputError(b.out_dir + ": cannot create the output directory");
  const std::filesystem::path base = std::filesystem::path(b.manifest).parent_path();
  std::istringstream in(text);
  std::string line;
  int lineno = 0, entry = -1;
  json::Array done, skipped, failed;
  while (std::getline(in, line)) {
    ++lineno;
    if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream ls(line);
    std::vector<std::string> words;
    for (std::string w; ls >> w;) words.push_back(w);
    if (words.empty()) continue;
    ++entry;
    if (entry % sel.shard_count != sel.shard_index) continue;
    const std::string where = b.manifest + ":" + std::to_string(lineno);
    GenerateArgs g;
    std::filesystem::path obj(words[0]);
    if (obj.is_relative()) obj = base / obj;
    g.object = obj.string();
    g.hand = b.hand;
    g.config = b.config;
    g.out = (std::filesystem::path(b.out_dir) / (obj.stem().string() + ".gmap")).string();
    try {
      for (std::size_t k = 1; k < words.size(); ++k) {
        const std::string& opt = words[k];
        if (k + 1 >= words.size()) throw InputError(where + ": option " + opt + " needs a value");
        const std::string& val = words[++k];
        auto number = [&]() {
          try {
            return std::stod(val);
          } catch (const std::exception&) {
            throw InputError(where + ": " + opt + " = '" + val + "' is not a number");
          }
        };
        if (opt == "--scale") g.scale = number();
        else if (opt == "--sigma") g.sigma = number();
        else if (opt == "--mu") g.mu = number();
        else if (opt == "--orientations") g.orientations = static_cast<int>(number());
        else if (opt == "--fingers") g.fingers = val;
        else throw InputError(where + ": unknown per-object option '" + opt + "' (--scale, --sigma, --orientations, --mu, --fingers)");
      }
      json::Object r = generateJob(g, false, true);
      bool was_skipped = false;
      for (const auto& [key, value] : r) was_skipped |= key == "status" && value.dump(-1) == "\"skipped\"";
      r.emplace_back("object", g.object);
      (was_skipped ? skipped : done).emplace_back(r);
      if (!globals().quiet && !b.json) std::fprintf(stderr, "%s %s\n", was_skipped ? "skipped" : "done   ", g.object.c_str());
    } catch (const std::exception& e) {
      failed.emplace_back(json::Object{{"object", g.object}, {"line", lineno}, {"error", e.what()}});
      if (!globals().quiet && !b.json) std::fprintf(stderr, "failed  %s: %s\n", g.object.c_str(), e.what());
    }
  }
  const json::Value summary = json::Object{{"manifest", b.manifest},
                                           {"shard", b.shard.empty() ? json::Value(nullptr) : json::Value(b.shard)},
                                           {"done", done},
                                           {"skipped", skipped},
                                           {"failed", failed}};
  const std::string name = b.shard.empty() ? "batch-summary.json" : "batch-summary-" + std::to_string(sel.shard_index) + "-of-" + std::to_string(sel.shard_count) + ".json";
  writeFileAtomic((std::filesystem::path(b.out_dir) / name).string(), summary.dump(2) + "\n");
  if (b.json) printJson(summary);
  return failed.empty() ? kExitOk : kExitError;
}

struct InfoArgs {
  std::string file;
  bool json = false;
};

json::Value stats(const std::vector<double>& v, int bins) {
  if (v.empty()) return json::Object{{"count", 0}};
  double lo = v[0], hi = v[0], sum = 0.0;
  for (double x : v) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    sum += x;
  }
  json::Array hist;
  std::vector<long long> h(static_cast<std::size_t>(bins), 0);
  for (double x : v) {
    int b = hi > lo ? static_cast<int>((x - lo) / (hi - lo) * bins) : 0;
    h[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))]++;
  }
  for (auto c : h) hist.emplace_back(c);
  return json::Object{{"count", v.size()}, {"min", lo}, {"mean", sum / v.size()}, {"max", hi}, {"histogram", hist}};
}

int runInfo(const InfoArgs& a) {
  const map::GraspMap m = map::loadMap(a.file);
  std::vector<double> eps, ricr;
  for (const auto& p : m.poses) {
    eps.push_back(p.epsilon);
    double s = 0;
    for (auto r : p.ricr_samples) s += r;
    ricr.push_back(s);
  }
  json::Object prov;
  for (const auto& [k, v] : m.provenance) prov.emplace_back(k, v);
  json::Array fingers;
  for (const auto& f : m.fingers) fingers.emplace_back(f);
  const json::Value out = json::Object{{"file", a.file},
                                       {"format_version", map::kFormatVersion},
                                       {"sigma", m.sigma},
                                       {"origin", toJson(m.origin)},
                                       {"grid", json::Array{m.dims.nx, m.dims.ny, m.dims.nz}},
                                       {"voxels", m.dims.size()},
                                       {"valid_voxels", m.validVoxels()},
                                       {"poses", m.poses.size()},
                                       {"fingers", fingers},
                                       {"epsilon", stats(eps, 10)},
                                       {"s_ricr_samples", stats(ricr, 10)},
                                       {"zone_inscribed_radius", m.zone_inscribed},
                                       {"zone_circumscribed_radius", m.zone_circumscribed},
                                       {"hand", json::Object{{"name", m.hand.name},
                                                             {"tcp", toJson(m.hand.tcp)},
                                                             {"proxy_spheres", m.hand.proxy_spheres.size()}}},
                                       {"provenance", prov}};
  if (a.json) {
    printJson(out);
  } else {
    std::printf("map             %s (format %u)\n", a.file.c_str(), map::kFormatVersion);
    std::printf("grid            %d x %d x %d voxels of %.4g m at (%.4f, %.4f, %.4f)\n", m.dims.nx, m.dims.ny, m.dims.nz,
                m.sigma, m.origin.x(), m.origin.y(), m.origin.z());
    std::printf("valid voxels    %zu of %zu, %zu poses\n", m.validVoxels(), m.dims.size(), m.poses.size());
    if (!eps.empty()) {
      double lo = 1e9, hi = 0, mean = 0;
      for (double e : eps) {
        lo = std::min(lo, e);
        hi = std::max(hi, e);
        mean += e / eps.size();
      }
      std::printf("epsilon         min %.4g, mean %.4g, max %.4g\n", lo, mean, hi);
    }
    std::printf("zones           inscribed %.4f m, circumscribed %.4f m (box of the poses' TCPs)\n", m.zone_inscribed,
                m.zone_circumscribed);
    std::printf("hand            %s, TCP (%.4f, %.4f, %.4f) m in the hand frame, %zu proxy spheres\n", m.hand.name.c_str(),
                m.hand.tcp.x(), m.hand.tcp.y(), m.hand.tcp.z(), m.hand.proxy_spheres.size());
    for (const auto& [k, v] : m.provenance) std::printf("  %s = %s\n", k.c_str(), v.c_str());
  }
  return kExitOk;
}

struct ExportArgs {
  std::string file, ply, color = "ricr", poses_csv, voxels_csv;
};

int runExport(const ExportArgs& a) {
  if (a.color != "ricr" && a.color != "epsilon") throw InputError("--color = '" + a.color + "': must be ricr or epsilon");
  if (a.ply.empty() && a.poses_csv.empty() && a.voxels_csv.empty()) {
    throw InputError("nothing to export: give --ply, --poses-csv and/or --voxels-csv");
  }
  const map::GraspMap m = map::loadMap(a.file);
  if (!a.ply.empty()) io::writeMapPly(m, a.color == "ricr" ? io::ExportColor::Ricr : io::ExportColor::Epsilon, a.ply);
  if (!a.poses_csv.empty()) io::writePosesCsv(m, a.poses_csv);
  if (!a.voxels_csv.empty()) io::writeVoxelsCsv(m, a.voxels_csv);
  if (!globals().quiet) {
    std::printf("exported %s: %zu valid voxels, %zu poses, %zu voxels\n", a.file.c_str(), m.validVoxels(), m.poses.size(),
                m.dims.size());
  }
  return kExitOk;
}

struct DiffArgs {
  std::string a, b;
  double tol_eps = 1e-9;
  double tol_value = 0.0;
  bool ignore_provenance = false;
  bool json = false;
};

int runDiff(const DiffArgs& d) {
  if (!(d.tol_eps >= 0.0) || !(d.tol_value >= 0.0)) throw InputError("tolerances must be >= 0");
  const map::GraspMap a = map::loadMap(d.a), b = map::loadMap(d.b);
  const io::DiffResult r = io::diffMaps(a, b, {d.tol_eps, d.tol_value, d.ignore_provenance});
  if (d.json) {
    printJson(json::Object{{"equal", r.equal}, {"differences", r.differences}, {"details", r.details}});
  } else if (r.equal) {
    std::printf("equal: %s and %s\n", d.a.c_str(), d.b.c_str());
  } else {
    std::printf("different: %zu difference(s); first ones:\n%s\n", r.differences, json::Value(r.details).dump(2).c_str());
  }
  return r.equal ? kExitOk : 1;
}

struct MergeArgs {
  std::vector<std::string> shards;
  std::string out;
};

int runMerge(const MergeArgs& a) {
  std::vector<map::GraspMap> shards;
  for (const auto& f : a.shards) shards.push_back(map::loadMap(f));
  const map::GraspMap m = generate::mergeShards(shards, a.shards);
  map::writeMap(m, a.out);
  if (!globals().quiet) std::printf("merged %zu shards into %s: %zu valid voxels, %zu poses\n", shards.size(), a.out.c_str(), m.validVoxels(), m.poses.size());
  return kExitOk;
}

}  // namespace

void addMapCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static GenerateArgs g;
  CLI::App* gc = app.add_subcommand("generate", "Generate the graspability map of an object for a hand");
  gc->add_option("--object", g.object, "Object mesh or point cloud")->required();
  gc->add_option("--hand", g.hand, "Hand description (YAML)")->required();
  gc->add_option("--config", g.config, "Generation defaults (YAML, e.g. config/generate.yaml)");
  gc->add_option("--scale", g.scale, "Scale of the object file's coordinates");
  gc->add_option("--sigma", g.sigma, "Voxel edge (m)");
  gc->add_option("--orientations", g.orientations, "Hand orientations per voxel");
  gc->add_option("--mu", g.mu, "Coulomb friction coefficient");
  gc->add_option("--fingers", g.fingers, "Participating fingers, e.g. thumb,index,middle");
  gc->add_option("--threads", g.threads, "Worker threads (0: all cores)");
  gc->add_option("--shard", g.shard, "Evaluate only slice I of N (voxels v with v % N == I) into a shard file; see merge");
  gc->add_option("--checkpoint-interval", g.checkpoint_seconds,
                 "Seconds between checkpoints (OUTPUT.ckpt; a rerun resumes from it), default 30");
  gc->add_option("--search", g.search, "Prototype search: fast (default) or exhaustive (every combination of takeable candidates: the oracle, slow)");
  gc->add_option("--nearest", g.nearest, "Nearest-valid-voxel table: edt (exact, linear time; default) or brute");
  gc->add_option("-o,--output", g.out, "Output map file (.gmap)")->required();
  gc->add_flag("--json", g.json, "Machine-readable summary");
  runners.emplace_back(gc, [] { return runGenerate(g); });

  static InfoArgs i;
  CLI::App* ic = app.add_subcommand("info", "Statistics and provenance of a map file");
  ic->add_option("file", i.file, "Map file (.gmap)")->required();
  ic->add_flag("--json", i.json, "Machine-readable output");
  runners.emplace_back(ic, [] { return runInfo(i); });

  static BatchArgs ba;
  CLI::App* bc = app.add_subcommand("batch", "Generate one map per object of a manifest; skips complete maps, continues past failures");
  bc->add_option("--manifest", ba.manifest, "One object file per line, optional per-object options")->required();
  bc->add_option("--hand", ba.hand, "Hand description (YAML)")->required();
  bc->add_option("--config", ba.config, "Generation defaults (YAML)");
  bc->add_option("--shard", ba.shard, "Only manifest entries e with e % N == I (Slurm arrays, indexed jobs, GNU parallel)");
  bc->add_option("-o,--output", ba.out_dir, "Output directory")->required();
  bc->add_flag("--json", ba.json, "Print the summary as JSON");
  runners.emplace_back(bc, [] { return runBatch(ba); });

  static MergeArgs mg;
  CLI::App* mc = app.add_subcommand("merge", "Merge the shards of one generate run into its map (byte-identical to a single run)");
  mc->add_option("shards", mg.shards, "Shard files (any order)")->required();
  mc->add_option("-o,--output", mg.out, "Output map file")->required();
  runners.emplace_back(mc, [] { return runMerge(mg); });

  static ExportArgs e;
  CLI::App* ec = app.add_subcommand("export", "Export a map: valid voxels as PLY (paper Fig. 1), poses and voxels as CSV");
  ec->add_option("file", e.file, "Map file (.gmap)")->required();
  ec->add_option("--ply", e.ply, "Valid voxel centres coloured by region size or quality");
  ec->add_option("--color", e.color, "ricr (default) or epsilon");
  ec->add_option("--poses-csv", e.poses_csv, "One line per pose");
  ec->add_option("--voxels-csv", e.voxels_csv, "One line per voxel with its nearest valid voxel");
  runners.emplace_back(ec, [] { return runExport(e); });

  static DiffArgs d;
  CLI::App* dc = app.add_subcommand("diff", "Compare two maps: exit 0 equal, 1 different, 2 error");
  dc->add_option("a", d.a, "First map")->required();
  dc->add_option("b", d.b, "Second map")->required();
  dc->add_option("--tolerance-epsilon", d.tol_eps, "Allowed |epsilon_a - epsilon_b|");
  dc->add_option("--tolerance-value", d.tol_value,
                 "Allowed difference of every other float (positions, q_goal, areas, ...)");
  dc->add_flag("--ignore-provenance", d.ignore_provenance, "Do not compare provenance (tool.version never is)");
  dc->add_flag("--json", d.json, "Machine-readable output");
  runners.emplace_back(dc, [] { return runDiff(d); });
}

}  // namespace graspmap::app
