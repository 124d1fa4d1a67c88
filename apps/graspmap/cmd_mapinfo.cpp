// graspmap info | export | diff: light commands (map reader and map tools only; docs/BUILDING.md)
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/io/map_export.hpp"
#include "graspmap/io/physics_report.hpp"
#ifdef GRASPMAP_FULL
#include "graspmap/io/map_hdf5.hpp"
#endif
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/mapped_map.hpp"

namespace graspmap::app {

namespace {

struct InfoArgs {
  std::string file;
  std::optional<std::string> physics;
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

/// The rank of quantile q among n sorted values: floor(q (n - 1)).
std::size_t rankOf(double q, std::size_t n) {
  return static_cast<std::size_t>(q * static_cast<double>(n - 1));
}

/// p10, median and p90 of values (reordered here): the median first, then p10 among the values
/// below it and p90 among those above (the same ranks, half the work).
template <class T>
std::array<T, 3> deciles(std::vector<T>& v) {
  const auto at = [&](double q) { return v.begin() + static_cast<std::ptrdiff_t>(rankOf(q, v.size())); };
  const auto mid = at(0.5), p10 = at(0.1), p90 = at(0.9);
  std::nth_element(v.begin(), mid, v.end());
  if (p10 < mid) std::nth_element(v.begin(), p10, mid);
  if (p90 > mid) std::nth_element(mid + 1, p90, v.end());
  return {*p10, *mid, *p90};
}

/// p10, median, p90 and max of the per-finger region sizes (count 0: there are none).
struct Spread {
  std::size_t count = 0;
  double p10 = 0, median = 0, p90 = 0, max = 0;
};

/// Of region sample counts: from their histogram (linear; the values at the ranks deciles takes).
Spread countSpread(const std::vector<std::uint32_t>& v) {
  if (v.empty()) return {};
  const std::uint32_t top = *std::max_element(v.begin(), v.end());
  std::vector<std::size_t> below(static_cast<std::size_t>(top) + 2, 0);  // below[x + 1]: values <= x
  for (const std::uint32_t x : v) ++below[static_cast<std::size_t>(x) + 1];
  for (std::size_t x = 1; x < below.size(); ++x) below[x] += below[x - 1];
  const auto valueAt = [&](std::size_t rank) {  // the least x with more than `rank` values <= x
    return static_cast<double>(std::upper_bound(below.begin() + 1, below.end(), rank) - (below.begin() + 1));
  };
  return {v.size(), valueAt(rankOf(0.1, v.size())), valueAt(rankOf(0.5, v.size())), valueAt(rankOf(0.9, v.size())),
          static_cast<double>(top)};
}

/// Of region areas (m^2, as stored in f32) in mm^2: ranked as f32, then scaled (x -> 1e6 x is
/// monotone: the values ranking the scaled ones would give).
Spread areaSpread(std::vector<float> v) {
  if (v.empty()) return {};
  const auto mm2 = [](float x) { return static_cast<double>(x) * 1e6; };
  const float top = *std::max_element(v.begin(), v.end());
  const auto [p10, median, p90] = deciles(v);
  return {v.size(), mm2(p10), mm2(median), mm2(p90), mm2(top)};
}

json::Value spreadJson(const Spread& s) {
  if (s.count == 0) return json::Object{{"count", 0}};
  return json::Object{{"count", s.count}, {"p10", s.p10}, {"median", s.median}, {"p90", s.p90}, {"max", s.max}};
}

/// v is -?[0-9]+\.[0-9]+ (by hand: std::regex trips GCC 12's -Werror=maybe-uninitialized in the
/// ASan build, -O1).
bool isDecimal(const std::string& v) {
  std::size_t i = v.size() > 0 && v[0] == '-' ? 1 : 0;
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < v.size() && v[i] >= '0' && v[i] <= '9') ++i;
    return i > from;
  };
  if (!digits() || i >= v.size() || v[i] != '.') return false;
  ++i;
  return digits() && i == v.size();
}

/// A provenance value as info's text shows it: a decimal number in its shortest form ("0.004" for
/// the "0.0040000000000000001" and "0.004000" that maps written so far hold), anything else as
/// stored. The file and info --json keep the stored text.
std::string provenanceText(const std::string& v) {
  if (!isDecimal(v)) return v;
  return numberText(std::strtod(v.c_str(), nullptr));
}

/// What info reads of the poses.
struct PoseStats {
  std::size_t pose_count = 0;
  std::vector<double> eps, ricr;  ///< per pose: epsilon, the regions' total sample count
  Spread region_samples, region_area;
};

/// info --json's object (not built for the text).
json::Object infoJson(const InfoArgs& a, const map::GraspMap& m, const PoseStats& st, const map::GraspMap* full,
                      const std::optional<map::PhysicsResults>& physics) {
  const auto& [pose_count, eps, ricr, region_samples, region_area] = st;
  json::Object prov;
  for (const auto& [k, v] : m.provenance) prov.emplace_back(k, v);
  json::Array fingers;
  for (const auto& f : m.fingers) fingers.emplace_back(f);
  json::Object out{
      {"file", a.file},
      {"format_version", map::kFormatVersion},
      {"sigma", m.sigma},
      {"origin", toJson(m.origin)},
      {"grid", json::Array{m.dims.nx, m.dims.ny, m.dims.nz}},
      {"voxels", m.dims.size()},
      {"valid_voxels", m.validVoxels()},
      {"poses", pose_count},
      {"fingers", fingers},
      {"epsilon", stats(eps, 10)},
      {"s_ricr_samples", stats(ricr, 10)},
      {"region_per_finger",
       json::Object{{"samples", spreadJson(region_samples)}, {"area_mm2", spreadJson(region_area)}}},
      {"region_surface_samples", m.object.region_points.size()},
      {"zone_inscribed_radius", m.zone_inscribed},
      {"zone_circumscribed_radius", m.zone_circumscribed},
      {"object", json::Object{{"center_of_mass", toJson(m.object.center_of_mass)},
                              {"gravity", toJson(m.object.gravity)},
                              {"bbox_min", toJson(m.object.bbox_min)},
                              {"bbox_max", toJson(m.object.bbox_max)},
                              {"inscribed_cylinder", json::Object{{"radius", m.object.cylinder_radius},
                                                                  {"h_top", m.object.cylinder_h_top},
                                                                  {"h_bottom", m.object.cylinder_h_bottom}}},
                              {"torque_scale", m.object.torque_scale},
                              {"samples", m.object.sample_points.size()}}},
      {"hand",
       json::Object{
           {"name", m.hand.name}, {"tcp", toJson(m.hand.tcp)}, {"proxy_spheres", m.hand.proxy_spheres.size()}}},
      {"provenance", prov}};
  json::Array physics_json;
  if (physics) {
    for (std::size_t k = 0; k < physics->mu.size(); ++k) {
      physics_json.push_back(io::physicsSummaryJson(io::summarizePhysics(*full, *physics, k)));
    }
  }
  if (physics) {
    out.emplace_back("physics_file", *a.physics);
    out.emplace_back("physics", physics_json);
  }
  return out;
}

int runInfo(const InfoArgs& a) {
  // The pose records are read one by one from the mapped file (checked whole first, as loadMap
  // checks it), not decoded into memory: a third of info's time on the mug's map.
  const map::MappedMap& mapped = mappedMapUntilExit(a.file);
  const map::GraspMap& m = mapped.map();  // no pose records: mapped.poseCount(), readPose
  std::optional<map::PhysicsResults> physics;
  const map::GraspMap* full = nullptr;  // with --physics: the summary reads every record
  if (a.physics) {
    full = &loadMapUntilExit(a.file);
    physics = loadPhysicsForMap(*a.physics, a.file, *full);
  }
  const std::size_t pose_count = mapped.poseCount();
  PoseStats st;
  st.pose_count = pose_count;
  std::vector<double>&eps = st.eps, &ricr = st.ricr;
  std::vector<std::uint32_t> finger_samples;
  std::vector<float> finger_area;  // m^2
  eps.reserve(pose_count);
  ricr.reserve(pose_count);
  finger_samples.reserve(pose_count * m.fingers.size());
  finger_area.reserve(pose_count * m.fingers.size());
  map::PoseRecord p;
  for (std::size_t i = 0; i < pose_count; ++i) {
    mapped.readPose(i, p, false);
    eps.push_back(p.epsilon);
    double s = 0;
    for (auto r : p.ricr_samples) {
      s += r;
      finger_samples.push_back(r);
    }
    finger_area.insert(finger_area.end(), p.ricr_area.begin(), p.ricr_area.end());
    ricr.push_back(s);
  }
  st.region_samples = countSpread(finger_samples);
  st.region_area = areaSpread(std::move(finger_area));
  const Spread &region_samples = st.region_samples, &region_area = st.region_area;
  if (a.json) {
    printJson(infoJson(a, m, st, full, physics));
  } else {
    std::printf("map             %s (format %u)\n", a.file.c_str(), map::kFormatVersion);
    std::printf("grid            %d x %d x %d voxels of %.4g m at (%s, %s, %s)\n", m.dims.nx, m.dims.ny, m.dims.nz,
                m.sigma, fixedText(m.origin.x(), 4).c_str(), fixedText(m.origin.y(), 4).c_str(),
                fixedText(m.origin.z(), 4).c_str());
    std::printf("valid voxels    %zu of %zu, %zu poses\n", m.validVoxels(), m.dims.size(), pose_count);
    if (!eps.empty()) {
      double lo = 1e9, hi = 0, mean = 0;
      for (double e : eps) {
        lo = std::min(lo, e);
        hi = std::max(hi, e);
        mean += e / eps.size();
      }
      std::printf("epsilon         min %.4g, mean %.4g, max %.4g\n", lo, mean, hi);
    }
    if (region_samples.count > 0) {
      const Spread &ds = region_samples, &da = region_area;
      std::printf(
          "regions         per finger p10 / median / p90: %.0f / %.0f / %.0f samples, %.3g / %.3g / %.3g mm^2"
          " (region surface %zu samples)\n",
          ds.p10, ds.median, ds.p90, da.p10, da.median, da.p90, m.object.region_points.size());
    }
    std::printf("zones           inscribed %s m, circumscribed %s m (box of the poses' TCPs)\n",
                fixedText(m.zone_inscribed, 4).c_str(), fixedText(m.zone_circumscribed, 4).c_str());
    const auto& o = m.object;
    std::printf("object          centre of mass (%s, %s, %s) m, gravity (%s, %s, %s), %zu samples\n",
                fixedText(o.center_of_mass.x(), 4).c_str(), fixedText(o.center_of_mass.y(), 4).c_str(),
                fixedText(o.center_of_mass.z(), 4).c_str(), fixedText(o.gravity.x(), 3).c_str(),
                fixedText(o.gravity.y(), 3).c_str(), fixedText(o.gravity.z(), 3).c_str(), o.sample_points.size());
    std::printf("                box (%s, %s, %s) .. (%s, %s, %s) m, torque scale %s m\n",
                fixedText(o.bbox_min.x(), 4).c_str(), fixedText(o.bbox_min.y(), 4).c_str(),
                fixedText(o.bbox_min.z(), 4).c_str(), fixedText(o.bbox_max.x(), 4).c_str(),
                fixedText(o.bbox_max.y(), 4).c_str(), fixedText(o.bbox_max.z(), 4).c_str(),
                fixedText(o.torque_scale, 4).c_str());
    std::printf("                inscribed cylinder r_c %s m, h_t %s m, h_b %s m\n",
                fixedText(o.cylinder_radius, 4).c_str(), fixedText(o.cylinder_h_top, 4).c_str(),
                fixedText(o.cylinder_h_bottom, 4).c_str());
    std::printf("hand            %s, TCP (%s, %s, %s) m in the hand frame, %zu proxy spheres\n",
                terminalText(m.hand.name).c_str(), fixedText(m.hand.tcp.x(), 4).c_str(),
                fixedText(m.hand.tcp.y(), 4).c_str(), fixedText(m.hand.tcp.z(), 4).c_str(),
                m.hand.proxy_spheres.size());
    for (const auto& [k, v] : m.provenance)
      std::printf("  %s = %s\n", terminalText(k).c_str(), terminalText(provenanceText(v)).c_str());
    if (physics) {
      std::printf("physics file    %s\n", a.physics->c_str());
      for (std::size_t k = 0; k < physics->mu.size(); ++k)
        std::printf("%s", io::physicsSummaryText(io::summarizePhysics(*full, *physics, k)).c_str());
    }
  }
  return kExitOk;
}

struct ExportArgs {
  std::string file, color = "ricr";
  std::optional<std::string> ply, poses_csv, voxels_csv, hdf5, physics;
  std::optional<double> mu;  ///< friction of the HDF5 success field (default: the results' first)
  bool json = false;
};

#ifdef GRASPMAP_FULL
/// The physics label of the HDF5 file: the results at --mu (exact), or at their first friction.
io::Hdf5Labels hdf5Labels(const ExportArgs& a, const map::PhysicsResults* physics) {
  io::Hdf5Labels labels;
  labels.physics = physics;
  if (physics && a.mu) {
    const int k = physics->muIndex(*a.mu);
    if (k < 0) {
      std::string have;
      for (const double v : physics->mu) have += (have.empty() ? "" : ", ") + numberText(v);
      throw InputError("--mu " + numberText(*a.mu) + ": " + *a.physics + " has results for mu = " + have);
    }
    labels.mu_index = static_cast<std::size_t>(k);
  }
  return labels;
}
#endif

/// All or nothing: every output is checked before the map is loaded, written to its temporary file,
/// and only when all are complete renamed into place (AtomicFileSet).
int runExport(const ExportArgs& a) {
  std::vector<std::pair<std::string, std::string>> outputs;  // option, path
  if (a.ply) outputs.emplace_back("--ply", *a.ply);
  if (a.poses_csv) outputs.emplace_back("--poses-csv", *a.poses_csv);
  if (a.voxels_csv) outputs.emplace_back("--voxels-csv", *a.voxels_csv);
  if (a.hdf5) outputs.emplace_back("--hdf5", *a.hdf5);
  if (outputs.empty()) throw InputError("nothing to export: give --ply, --poses-csv, --voxels-csv and/or --hdf5");
  if (a.physics && !a.poses_csv && !a.hdf5) {
    throw InputError("--physics: adds columns to --poses-csv and labels to --hdf5; give one of them");
  }
  if (a.mu && !(a.physics && a.hdf5))
    throw InputError("--mu: the friction of --hdf5's physics label; give --hdf5 and --physics");
#ifndef GRASPMAP_FULL
  // The light executable hands --hdf5 to graspmap-full (main_light.cpp); reaching here is a bug.
  if (a.hdf5) throw NotImplementedError("--hdf5 is written by graspmap-full");
#endif
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    checkOutputFile(outputs[i].second);
    for (std::size_t j = 0; j < i; ++j) {
      if (sameOutputPath(outputs[i].second, outputs[j].second)) {
        throw InputError(outputs[i].second + ": given to both " + outputs[j].first + " and " + outputs[i].first);
      }
    }
  }
  const map::GraspMap& m = loadMapUntilExit(a.file);
  std::optional<map::PhysicsResults> physics;
  if (a.physics) physics = loadPhysicsForMap(*a.physics, a.file, m);
  AtomicFileSet files;
  json::Array written;  // {option, path, bytes}, in the order of the outputs
  const auto add = [&](const std::string& option, const std::string& path, const std::string& bytes) {
    files.add(path, bytes);
    written.emplace_back(json::Object{{"option", option}, {"path", path}, {"bytes", bytes.size()}});
  };
  if (a.ply) add("--ply", *a.ply, io::mapPly(m, a.color == "ricr" ? io::ExportColor::Ricr : io::ExportColor::Epsilon));
  if (a.poses_csv) add("--poses-csv", *a.poses_csv, io::posesCsv(m, physics ? &*physics : nullptr));
  if (a.voxels_csv) add("--voxels-csv", *a.voxels_csv, io::voxelsCsv(m));
#ifdef GRASPMAP_FULL
  if (a.hdf5) add("--hdf5", *a.hdf5, io::mapHdf5(m, hdf5Labels(a, physics ? &*physics : nullptr)));
#endif
  files.commit();
  if (a.json) {
    printJson(json::Object{{"map", a.file},
                           {"files", written},
                           {"valid_voxels", m.validVoxels()},
                           {"poses", m.poses.size()},
                           {"voxels", m.dims.size()}});
  } else {
    std::printf("exported %s: %zu valid voxels, %zu poses, %zu voxels\n", a.file.c_str(), m.validVoxels(),
                m.poses.size(), m.dims.size());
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
  const io::DiffOptions options{d.tol_eps, d.tol_value, d.ignore_provenance};
  options.validate();  // before the maps are loaded
  const map::GraspMap a = map::loadMap(d.a), b = map::loadMap(d.b);
  const io::DiffResult r = io::diffMaps(a, b, options);
  if (d.json) {
    printJson(json::Object{{"equal", r.equal}, {"differences", r.differences}, {"details", r.details}});
  } else if (r.equal) {
    std::printf("equal: %s and %s\n", d.a.c_str(), d.b.c_str());
  } else {
    std::printf("different: %zu difference(s); first ones:\n%s\n", r.differences,
                json::Value(r.details).dump(2).c_str());
  }
  return r.equal ? kExitOk : 1;
}

}  // namespace

void addMapInfoCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static InfoArgs i;
  CLI::App* ic = addCommand(app, "info");
  ic->add_option("file", i.file, "Map file (.gmap)")->required();
  ic->add_option("--physics", i.physics,
                 "Physics results of this map (graspmap physics -o): pass rates, by epsilon decile, rank correlations");
  addJsonFlag(ic, i.json);
  runners.emplace_back(ic, [] { return runInfo(i); });

  static ExportArgs e;
  CLI::App* ec = addCommand(app, "export");
  ec->add_option("file", e.file, "Map file (.gmap)")->required();
  ec->add_option("--ply", e.ply, "Valid voxel centres coloured by region size or quality");
  ec->add_option("--color", e.color, "ricr (default) or epsilon")->check(oneOf("--color", {"ricr", "epsilon"}));
  ec->add_option("--poses-csv", e.poses_csv, "One line per pose");
  ec->add_option("--voxels-csv", e.voxels_csv, "One line per voxel with its nearest valid voxel");
  ec->add_option("--physics", e.physics,
                 "Physics results of this map: columns of --poses-csv (pass, failure, worst motion per mu) and "
                 "--hdf5's grasps/qualities (ACRONYM's flex/object_in_gripper)");
  ec->add_option("--mu", e.mu,
                 "With --hdf5 and --physics: the friction of the ACRONYM success field (default: the first)");
  ec->add_option("--hdf5", e.hdf5, "The whole map as HDF5 (layout: docs/hdf5.md; grasps/transforms N x 4 x 4, ...)");
  addJsonFlag(ec, e.json, "What was written as JSON: each file's option, path and bytes, the map's counts");
  runners.emplace_back(ec, [] { return runExport(e); });

  static DiffArgs d;
  CLI::App* dc = addCommand(app, "diff");
  dc->add_option("a", d.a, "First map")->required();
  dc->add_option("b", d.b, "Second map")->required();
  dc->add_option("--tolerance-epsilon", d.tol_eps, "Allowed |epsilon_a - epsilon_b|");
  dc->add_option("--tolerance-value", d.tol_value,
                 "Allowed difference of every other float (positions, q_goal, areas, ...)");
  dc->add_flag("--ignore-provenance", d.ignore_provenance, "Do not compare provenance (tool.version never is)");
  addJsonFlag(dc, d.json);
  runners.emplace_back(dc, [] { return runDiff(d); });
}

}  // namespace graspmap::app
