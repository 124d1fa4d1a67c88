// graspmap lookup: the stored poses of a voxel, a pose by index, or the nearest valid voxel to a
// point, read from the map alone (a light command: map reader only, milliseconds).
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/map/map_file.hpp"
#include "graspmap/map/mapped_map.hpp"
#include "graspmap/map/physics_results.hpp"

namespace graspmap::app {

namespace {

struct LookupArgs {
  std::string file;
  std::optional<std::string> voxel, point;
  std::optional<long long> pose;
  bool json = false;
  bool regions = false;                ///< every pose's region points too
  std::optional<std::string> physics;  ///< physics results of the map: each pose's label
  std::optional<double> physics_mu;
};

/// What is shown of each pose beside its record: the region points, the physics label.
struct View {
  bool regions = false;
  const map::PhysicsResults* physics = nullptr;
  std::size_t mu_index = 0;
  std::vector<std::int64_t> record_of;  ///< per map pose: its record in physics->results[mu_index], or -1
};

View makeView(const LookupArgs& a, const map::MappedMap& mapped, std::optional<map::PhysicsResults>& kept) {
  View v;
  v.regions = a.regions;
  if (a.physics_mu && !a.physics) throw InputError("--physics-mu needs --physics");
  if (!a.physics) return v;
  kept = loadPhysicsForMap(*a.physics, a.file, mapped.poseCount());
  v.physics = &*kept;
  v.mu_index = physicsMuIndex(*kept, a.physics_mu, *a.physics);
  v.record_of.assign(mapped.poseCount(), -1);
  for (std::size_t k = 0; k < kept->poses.size(); ++k) v.record_of[kept->poses[k]] = static_cast<std::int64_t>(k);
  return v;
}

const map::PhysicsPoseResult* label(const View& v, std::size_t pose) {
  if (!v.physics || v.record_of[pose] < 0) return nullptr;
  return &v.physics->results[v.mu_index][static_cast<std::size_t>(v.record_of[pose])];
}

json::Value physicsJson(const View& v, std::size_t pose) {
  const map::PhysicsPoseResult* r = label(v, pose);
  json::Object o{{"mu", v.physics->mu[v.mu_index]}, {"checked", r != nullptr}};
  if (!r) return o;
  o.emplace_back("pass", r->pass);
  o.emplace_back("failure", map::failureName(r->failure));
  o.emplace_back("worst_displacement", static_cast<double>(r->worstDisplacement()));
  o.emplace_back("worst_rotation", static_cast<double>(r->worstRotation()));
  if (r->robustness_trials > 0) {
    o.emplace_back("robustness", json::Object{{"trials", static_cast<int>(r->robustness_trials)},
                                              {"held", static_cast<int>(r->robustness_held)},
                                              {"fraction", r->robustness()}});
  } else {
    o.emplace_back("robustness", nullptr);
  }
  return o;
}

void printPhysics(const View& v, std::size_t pose) {
  const std::string mu = numberText(v.physics->mu[v.mu_index]);
  const map::PhysicsPoseResult* r = label(v, pose);
  if (!r) {
    std::printf("    physics  mu %s: not checked\n", mu.c_str());
    return;
  }
  const std::string verdict =
      r->pass ? std::string("holds") : std::string("fails (") + map::failureName(r->failure) + ")";
  std::printf("    physics  mu %s: %s, worst %s m, %s deg", mu.c_str(), verdict.c_str(),
              fixedText(static_cast<double>(r->worstDisplacement()), 4).c_str(),
              fixedText(static_cast<double>(r->worstRotation()) * 180.0 / M_PI, 2).c_str());
  if (r->robustness_trials > 0)
    std::printf(", robustness %d of %d", static_cast<int>(r->robustness_held), static_cast<int>(r->robustness_trials));
  std::printf("\n");
}

/// The region points of finger f of pose r: [first, last) into r.region.
std::pair<std::size_t, std::size_t> regionSpan(const map::PoseRecord& r, std::size_t f) {
  std::size_t first = 0;
  for (std::size_t g = 0; g < f; ++g) first += r.ricr_samples[g];
  return {first, r.region.empty() ? first : first + r.ricr_samples[f]};
}

std::array<std::int32_t, 3> parseVoxel(const std::string& text, const map::GridDims& d) {
  const std::vector<double> v = parseNumberList(text, "--voxel", 3, "expected three integers i,j,k");
  std::array<std::int32_t, 3> ijk{};
  const std::int32_t n[3] = {d.nx, d.ny, d.nz};
  for (int a = 0; a < 3; ++a) {
    if (v[static_cast<std::size_t>(a)] != std::floor(v[static_cast<std::size_t>(a)]) ||
        v[static_cast<std::size_t>(a)] < 0 || v[static_cast<std::size_t>(a)] >= n[a])
      throw InputError("--voxel = '" + text + "': " + "ijk"[a] + " must be an integer in [0, " + std::to_string(n[a]) +
                       ") (grid " + std::to_string(d.nx) + " x " + std::to_string(d.ny) + " x " + std::to_string(d.nz) +
                       ")");
    ijk[static_cast<std::size_t>(a)] = static_cast<std::int32_t>(v[static_cast<std::size_t>(a)]);
  }
  return ijk;
}

json::Value floats(const std::vector<float>& v) {
  json::Array a;
  for (float x : v) a.emplace_back(static_cast<double>(x));
  return a;
}

json::Value poseJson(const map::MappedMap& mapped, std::size_t i, const View& view) {
  const map::GraspMap& m = mapped.map();
  const map::PoseRecord r = mapped.pose(i, view.regions);
  json::Array contacts, ricr;
  for (std::size_t f = 0; f < r.contacts.size(); ++f) {
    const Eigen::Vector3f& p = m.object.sample_points[r.contacts[f]];
    json::Object c{{"finger", m.fingers[f]},
                   {"sample", r.contacts[f]},
                   {"point", toJson(p.cast<double>())},
                   {"normal", toJson(m.object.sample_normals[r.contacts[f]].cast<double>())}};
    if (view.regions) {  // the region's points on the map's region surface (none in a map without one)
      json::Array pts;
      const auto [first, last] = regionSpan(r, f);
      for (std::size_t k = first; k < last; ++k) {
        const std::uint32_t s = r.region[k];
        pts.emplace_back(json::Object{{"sample", s},
                                      {"point", toJson(m.object.region_points[s].cast<double>())},
                                      {"normal", toJson(m.object.region_normals[s].cast<double>())}});
      }
      c.emplace_back("region", pts);
    }
    contacts.emplace_back(std::move(c));
  }
  for (auto s : r.ricr_samples) ricr.emplace_back(s);
  json::Object out{
      {"pose", i},
      {"position", toJson(r.position.cast<double>())},
      {"orientation", json::Array{static_cast<double>(r.orientation.w()), static_cast<double>(r.orientation.x()),
                                  static_cast<double>(r.orientation.y()), static_cast<double>(r.orientation.z())}},
      {"tcp", toJson(m.poseTcp(r))},
      {"epsilon", static_cast<double>(r.epsilon)},
      {"s_ricr", ricr},
      {"ricr_area", floats(r.ricr_area)},
      {"q_goal", floats(r.q_goal)},
      {"contacts", contacts}};
  if (view.physics) out.emplace_back("physics", physicsJson(view, i));
  return out;
}

json::Value voxelJson(const map::MappedMap& mapped, std::size_t v, const View& view) {
  const map::GraspMap& m = mapped.map();
  const auto ijk = m.dims.ijk(v);
  json::Array poses;
  for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p)
    poses.push_back(poseJson(mapped, p, view));
  json::Value nearest = nullptr;
  if (m.nearest[v] >= 0) {
    const auto n = m.dims.ijk(static_cast<std::size_t>(m.nearest[v]));
    nearest = json::Object{{"voxel", json::Array{n[0], n[1], n[2]}},
                           {"distance", static_cast<double>(m.nearest_distance[v])}};
  }
  return json::Object{{"voxel", json::Array{ijk[0], ijk[1], ijk[2]}},
                      {"center", toJson(m.voxelCenter(v))},
                      {"poses", poses},
                      {"nearest_valid", nearest}};
}

void printPose(const map::MappedMap& mapped, std::size_t i, const View& view) {
  const map::GraspMap& m = mapped.map();
  const map::PoseRecord r = mapped.pose(i, view.regions);
  const Eigen::Vector3d tcp = m.poseTcp(r);
  std::printf("  pose %zu: epsilon %.6g, hand (%s, %s, %s) m, q (%s, %s, %s, %s), TCP (%s, %s, %s)\n", i,
              static_cast<double>(r.epsilon), fixedText(static_cast<double>(r.position.x()), 5).c_str(),
              fixedText(static_cast<double>(r.position.y()), 5).c_str(),
              fixedText(static_cast<double>(r.position.z()), 5).c_str(),
              fixedText(static_cast<double>(r.orientation.w()), 5).c_str(),
              fixedText(static_cast<double>(r.orientation.x()), 5).c_str(),
              fixedText(static_cast<double>(r.orientation.y()), 5).c_str(),
              fixedText(static_cast<double>(r.orientation.z()), 5).c_str(), fixedText(tcp.x(), 4).c_str(),
              fixedText(tcp.y(), 4).c_str(), fixedText(tcp.z(), 4).c_str());
  for (std::size_t f = 0; f < r.contacts.size(); ++f) {
    const Eigen::Vector3f& p = m.object.sample_points[r.contacts[f]];
    std::printf("    %-8s contact (%s, %s, %s) m, ICR %u samples, %.3g cm^2\n", terminalText(m.fingers[f]).c_str(),
                fixedText(static_cast<double>(p.x()), 4).c_str(), fixedText(static_cast<double>(p.y()), 4).c_str(),
                fixedText(static_cast<double>(p.z()), 4).c_str(), r.ricr_samples[f],
                static_cast<double>(r.ricr_area[f]) * 1e4);
    if (!view.regions) continue;
    const auto [first, last] = regionSpan(r, f);
    if (first == last) std::printf("      (the map stores no region points)\n");
    for (std::size_t k = first; k < last; ++k) {
      const std::uint32_t s = r.region[k];
      const Eigen::Vector3f &q = m.object.region_points[s], &n = m.object.region_normals[s];
      std::printf("      region sample %u (%s, %s, %s) m, normal (%s, %s, %s)\n", s,
                  fixedText(static_cast<double>(q.x()), 4).c_str(), fixedText(static_cast<double>(q.y()), 4).c_str(),
                  fixedText(static_cast<double>(q.z()), 4).c_str(), fixedText(static_cast<double>(n.x()), 3).c_str(),
                  fixedText(static_cast<double>(n.y()), 3).c_str(), fixedText(static_cast<double>(n.z()), 3).c_str());
    }
  }
  std::printf("    q_goal");
  for (float q : r.q_goal) std::printf(" %s", fixedText(static_cast<double>(q), 4).c_str());
  std::printf(" rad\n");
  if (view.physics) printPhysics(view, i);
}

void printVoxel(const map::MappedMap& mapped, std::size_t v, const View& view) {
  const map::GraspMap& m = mapped.map();
  const auto ijk = m.dims.ijk(v);
  const Eigen::Vector3d c = m.voxelCenter(v);
  std::printf("voxel (%d, %d, %d), centre (%s, %s, %s) m: %u poses\n", ijk[0], ijk[1], ijk[2],
              fixedText(c.x(), 5).c_str(), fixedText(c.y(), 5).c_str(), fixedText(c.z(), 5).c_str(), m.voxel_count[v]);
  for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p) printPose(mapped, p, view);
  if (m.voxel_count[v] == 0) {
    if (m.nearest[v] < 0) {
      std::printf("  the map has no valid voxel\n");
    } else {
      const auto n = m.dims.ijk(static_cast<std::size_t>(m.nearest[v]));
      std::printf("  nearest valid voxel (%d, %d, %d) at %s m\n", n[0], n[1], n[2],
                  fixedText(static_cast<double>(m.nearest_distance[v]), 4).c_str());
    }
  }
}

int runLookup(const LookupArgs& a) {
  const int given = (a.voxel ? 1 : 0) + (a.pose ? 1 : 0) + (a.point ? 1 : 0);
  if (given != 1) throw InputError("give exactly one of --voxel i,j,k, --pose N and --point x,y,z");
  // The map checked whole, only the poses printed read from the file (not every record decoded).
  const map::MappedMap& mapped = mappedMapUntilExit(a.file);
  const map::GraspMap& m = mapped.map();  // no pose records: mapped.poseCount(), mapped.pose
  std::optional<map::PhysicsResults> physics;
  const View view = makeView(a, mapped, physics);
  json::Value out;
  if (a.voxel) {
    const auto ijk = parseVoxel(*a.voxel, m.dims);
    const std::size_t v = m.dims.index(ijk[0], ijk[1], ijk[2]);
    if (a.json) {
      out = voxelJson(mapped, v, view);
    } else {
      printVoxel(mapped, v, view);
    }
  } else if (a.pose) {
    if (*a.pose < 0 || static_cast<std::size_t>(*a.pose) >= mapped.poseCount())
      throw InputError("--pose = " + std::to_string(*a.pose) + ": not a pose index of the map (0 .. " +
                       std::to_string(static_cast<long long>(mapped.poseCount()) - 1) + ")");
    const auto i = static_cast<std::size_t>(*a.pose);
    std::size_t v = 0;  // the voxel holding pose i (poses of a voxel are contiguous)
    for (std::size_t k = 0; k < m.dims.size(); ++k)
      if (m.voxel_count[k] > 0 && i >= m.voxel_first[k] && i < m.voxel_first[k] + m.voxel_count[k]) v = k;
    const auto ijk = m.dims.ijk(v);
    if (a.json) {
      out = json::Object{{"voxel", json::Array{ijk[0], ijk[1], ijk[2]}}, {"record", poseJson(mapped, i, view)}};
    } else {
      std::printf("voxel (%d, %d, %d)\n", ijk[0], ijk[1], ijk[2]);
      printPose(mapped, i, view);
    }
  } else {
    const Eigen::Vector3d p = parseVec3(*a.point, "--point");
    const Eigen::Vector3d g = (p - m.origin) / m.sigma;
    const bool inside =
        g.x() >= 0 && g.y() >= 0 && g.z() >= 0 && g.x() < m.dims.nx && g.y() < m.dims.ny && g.z() < m.dims.nz;
    if (!inside)
      throw InputError("--point = '" + *a.point + "': outside the map's grid (" + numberText(m.origin.x()) + ", " +
                       numberText(m.origin.y()) + ", " + numberText(m.origin.z()) + ") + " + std::to_string(m.dims.nx) +
                       " x " + std::to_string(m.dims.ny) + " x " + std::to_string(m.dims.nz) + " voxels of " +
                       numberText(m.sigma) + " m");
    const std::size_t v = m.dims.index(static_cast<std::int32_t>(g.x()), static_cast<std::int32_t>(g.y()),
                                       static_cast<std::int32_t>(g.z()));
    const std::int32_t nv = m.nearest[v];
    if (a.json) {
      out = json::Object{
          {"point", toJson(p)},
          {"voxel", voxelJson(mapped, v, view)},
          {"nearest_valid", nv < 0 ? json::Value(nullptr) : voxelJson(mapped, static_cast<std::size_t>(nv), view)}};
    } else {
      std::printf("point (%s, %s, %s) m is in ", fixedText(p.x(), 5).c_str(), fixedText(p.y(), 5).c_str(),
                  fixedText(p.z(), 5).c_str());
      printVoxel(mapped, v, view);
      if (nv >= 0 && static_cast<std::size_t>(nv) != v) {
        std::printf("nearest valid: ");
        printVoxel(mapped, static_cast<std::size_t>(nv), view);
      }
    }
  }
  if (a.json) printJson(out);
  return kExitOk;
}

}  // namespace

void addLookupCommands(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& runners) {
  static LookupArgs l;
  CLI::App* lc = addCommand(app, "lookup");
  lc->add_option("file", l.file, "Map file (.gmap)")->required();
  lc->add_option("--voxel", l.voxel, "Voxel i,j,k: its poses (or its nearest valid voxel when it has none)");
  // Only an index beyond 64 bits is refused here (CLI11 would clamp it); the map's range is checked
  // by runLookup with the map's pose count in the message.
  lc->add_option("--pose", l.pose, "Global pose index")
      ->check(inRange("--pose", std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max()));
  lc->add_option("--point", l.point, "Point x,y,z (m, object frame): its voxel and the nearest valid voxel's poses");
  lc->add_flag("--regions", l.regions,
               "With each contact, its finger's reachable ICR: every region sample's point and normal");
  lc->add_option("--physics", l.physics,
                 "Physics results of this map (graspmap physics -o): each pose's label (holds, failure, robustness)");
  lc->add_option("--physics-mu", l.physics_mu, "With --physics: the friction of the label (default: the first)");
  addJsonFlag(lc, l.json);
  runners.emplace_back(lc, [] { return runLookup(l); });
}

}  // namespace graspmap::app
