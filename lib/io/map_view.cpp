#include "graspmap/io/map_view.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/core/json.hpp"
#include "graspmap/fixture/fixture.hpp"
#include "graspmap/io/map_export.hpp"
#include "view_assets.hpp"

namespace graspmap::io {

namespace {

constexpr std::size_t kMaxTrajectoryRows = 10'000'000;

/// One array of the binary block: little-endian, 4-byte aligned, `components` values per item.
struct Blob {
  std::string bytes;
  json::Array arrays;

  template <class T>
  void add(const std::string& name, const char* type, std::size_t components, const std::vector<T>& values) {
    while (bytes.size() % 4 != 0) bytes.push_back('\0');
    const std::size_t offset = bytes.size();
    bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    arrays.emplace_back(json::Object{{"name", name},
                                     {"type", type},
                                     {"components", components},
                                     {"count", values.size() / components},
                                     {"offset", offset}});
  }
};

std::string base64(const std::string& in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= in.size(); i += 3) {
    const auto n = (static_cast<std::uint32_t>(static_cast<unsigned char>(in[i])) << 16) |
                   (static_cast<std::uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8) |
                   static_cast<unsigned char>(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out.push_back(kAlphabet[(n >> s) & 63]);
  }
  if (const std::size_t rest = in.size() - i; rest > 0) {
    std::uint32_t n = static_cast<std::uint32_t>(static_cast<unsigned char>(in[i])) << 16;
    if (rest == 2) n |= static_cast<std::uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8;
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(n >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

json::Value vec(const Eigen::Vector3d& v) {
  return json::Array{v.x(), v.y(), v.z()};
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

double parseCell(const std::string& cell, const std::string& where) {
  double v = 0.0;
  const char* end = cell.data() + cell.size();
  const auto r = std::from_chars(cell.data(), end, v);
  if (cell.empty() || r.ec != std::errc() || r.ptr != end) throw InputError(where + ": '" + cell + "' is not a number");
  if (!std::isfinite(v)) throw InputError(where + ": " + cell + " is not finite");
  return v;
}

std::uint8_t parseZone(const std::string& cell, const std::string& where) {
  using fixture::Zone;
  for (Zone z : {Zone::Outer, Zone::Interpolation, Zone::Buffer, Zone::Autonomous, Zone::Grasp})
    if (cell == fixture::toString(z)) return static_cast<std::uint8_t>(z);
  throw InputError(where + ": unknown zone '" + cell +
                   "' (expected outer, interpolation, buffer, autonomous or grasp)");
}

}  // namespace

ViewTrajectory parseTrajectoryCsv(const std::string& text, const std::string& source, std::size_t pose_count) {
  ViewTrajectory tr;
  tr.name = std::filesystem::path(source).filename().string();
  std::size_t pos = 0, line_no = 0;
  auto nextLine = [&](std::string& line) {
    if (pos >= text.size()) return false;
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    line = text.substr(pos, nl - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl + 1;
    ++line_no;
    return true;
  };
  std::string line;
  if (!nextLine(line)) throw InputError(source + ": empty file (expected a trajectory CSV from graspmap replay)");
  const std::vector<std::string> header = splitCsvLine(line);
  auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(source + ": line 1: no column '" + name +
                       "' (expected the header of graspmap replay's trajectory.csv)");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ct = column("t"), cx = column("x"), cy = column("y"), cz = column("z"), czone = column("zone"),
                    ctarget = column("target");
  double previous_t = 0.0;
  std::string previous_text;
  while (nextLine(line)) {
    if (line.empty() && pos >= text.size()) break;  // the final newline
    const std::string where_line = source + ": line " + std::to_string(line_no);
    const std::vector<std::string> cells = splitCsvLine(line);
    if (cells.size() != header.size())
      throw InputError(where_line + ": " + std::to_string(cells.size()) + " columns, the header has " +
                       std::to_string(header.size()));
    if (tr.t.size() >= kMaxTrajectoryRows)
      throw InputError(source + ": more than " + std::to_string(kMaxTrajectoryRows) + " rows");
    auto cell = [&](std::size_t c) { return parseCell(cells[c], where_line + ", column " + header[c]); };
    const double t = cell(ct);
    if (!tr.t.empty() && t < previous_t)
      throw InputError(where_line + ", column t: time " + cells[ct] + " goes back (previous " + previous_text + ")");
    previous_t = t;
    previous_text = cells[ct];
    tr.t.push_back(static_cast<float>(t));
    tr.tcp.emplace_back(static_cast<float>(cell(cx)), static_cast<float>(cell(cy)), static_cast<float>(cell(cz)));
    tr.zone.push_back(parseZone(cells[czone], where_line + ", column zone"));
    const double target = cell(ctarget);
    if (target != std::floor(target) || target < -1 || target >= static_cast<double>(pose_count))
      throw InputError(where_line + ", column target: " + cells[ctarget] + " is not -1 or a pose index of the map (" +
                       std::to_string(pose_count) + " poses)");
    tr.target.push_back(static_cast<std::int32_t>(target));
  }
  if (tr.t.empty()) throw InputError(source + ": no rows after the header");
  return tr;
}

namespace {

/// The physics labels (with input.physics): per pose -1 not checked, 0 fails, 1 holds, and the
/// robustness (-1 not measured); per valid voxel the fraction of its checked poses that hold and its
/// most robust pose's figure (-1: none checked / measured). Returns the header's "physics" entry.
json::Value addPhysicsLabels(const ViewInput& input, Blob& blob) {
  if (!input.physics) return nullptr;
  const map::GraspMap& m = *input.map;
  const map::PhysicsResults& pr = *input.physics;
  std::vector<std::int32_t> p_holds(m.poses.size(), -1);
  std::vector<float> p_robust(m.poses.size(), -1.0f), v_holds, v_robust;
  std::size_t passed = 0, robust = 0;
  for (const map::PhysicsPoseResult& r : pr.results.at(input.physics_mu)) {
    p_holds[r.pose] = r.pass ? 1 : 0;
    passed += r.pass ? 1 : 0;
    if (r.robustness_trials > 0) {
      p_robust[r.pose] = static_cast<float>(r.robustness());
      ++robust;
    }
  }
  for (const VoxelBest& b : bestPerValidVoxel(m)) {
    int checked = 0, held = 0;
    float best = -1.0f;
    for (std::uint32_t p = m.voxel_first[b.voxel]; p < m.voxel_first[b.voxel] + m.voxel_count[b.voxel]; ++p) {
      checked += p_holds[p] >= 0 ? 1 : 0;
      held += p_holds[p] > 0 ? 1 : 0;
      best = std::max(best, p_robust[p]);
    }
    v_holds.push_back(checked > 0 ? static_cast<float>(held) / static_cast<float>(checked) : -1.0f);
    v_robust.push_back(best);
  }
  blob.add("voxel_holds", "f32", 1, v_holds);
  blob.add("voxel_robustness", "f32", 1, v_robust);
  blob.add("pose_holds", "i32", 1, p_holds);
  blob.add("pose_robustness", "f32", 1, p_robust);
  return json::Object{{"mu", pr.mu.at(input.physics_mu)},
                      {"checked", pr.poses.size()},
                      {"passed", passed},
                      {"robustness_measured", robust}};
}

}  // namespace

std::string viewData(const ViewInput& input) {
  if (input.map == nullptr) throw std::logic_error("viewData: no map");
  const map::GraspMap& m = *input.map;
  const std::size_t fingers = m.fingers.size(), dofs = m.totalDofs();

  // Valid voxels with the best pose's epsilon and total region size (as `export --ply`).
  std::vector<std::uint32_t> v_ijk, v_first, v_count;
  std::vector<float> v_center, v_eps, v_ricr;
  double eps_min = INFINITY, eps_max = 0.0, ricr_min = INFINITY, ricr_max = 0.0;
  for (const VoxelBest& b : bestPerValidVoxel(m)) {
    const std::size_t v = b.voxel;
    const double e = b.epsilon, r = b.ricr;
    for (auto c : m.dims.ijk(v)) v_ijk.push_back(static_cast<std::uint32_t>(c));
    const Eigen::Vector3d c = m.voxelCenter(v);
    for (int a = 0; a < 3; ++a) v_center.push_back(static_cast<float>(c[a]));
    v_first.push_back(m.voxel_first[v]);
    v_count.push_back(m.voxel_count[v]);
    v_eps.push_back(static_cast<float>(e));
    v_ricr.push_back(static_cast<float>(r));
    eps_min = std::min(eps_min, e);
    eps_max = std::max(eps_max, e);
    ricr_min = std::min(ricr_min, r);
    ricr_max = std::max(ricr_max, r);
  }
  if (v_eps.empty()) eps_min = ricr_min = 0.0;

  std::vector<float> p_pos, p_quat, p_tcp, p_eps, p_area, p_q;
  std::vector<std::uint32_t> p_ricr, p_contacts, p_region, p_region_first;
  for (std::size_t i = 0; i < m.poses.size(); ++i) {
    const map::PoseRecord& r = m.poses[i];
    for (int a = 0; a < 3; ++a) p_pos.push_back(r.position[a]);
    for (float q : {r.orientation.w(), r.orientation.x(), r.orientation.y(), r.orientation.z()}) p_quat.push_back(q);
    const Eigen::Vector3d tcp = m.poseTcp(i);
    for (int a = 0; a < 3; ++a) p_tcp.push_back(static_cast<float>(tcp[a]));
    p_eps.push_back(r.epsilon);
    p_ricr.insert(p_ricr.end(), r.ricr_samples.begin(), r.ricr_samples.end());
    p_area.insert(p_area.end(), r.ricr_area.begin(), r.ricr_area.end());
    p_contacts.insert(p_contacts.end(), r.contacts.begin(), r.contacts.end());
    p_region_first.push_back(static_cast<std::uint32_t>(p_region.size()));
    p_region.insert(p_region.end(), r.region.begin(), r.region.end());
    p_q.insert(p_q.end(), r.q_goal.begin(), r.q_goal.end());
  }

  std::vector<float> s_points, s_normals;
  for (std::size_t i = 0; i < m.object.sample_points.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      s_points.push_back(m.object.sample_points[i][a]);
      s_normals.push_back(m.object.sample_normals[i][a]);
    }

  Blob blob;
  blob.add("voxel_ijk", "u32", 3, v_ijk);
  blob.add("voxel_center", "f32", 3, v_center);
  blob.add("voxel_first", "u32", 1, v_first);
  blob.add("voxel_count", "u32", 1, v_count);
  blob.add("voxel_epsilon", "f32", 1, v_eps);
  blob.add("voxel_ricr", "f32", 1, v_ricr);
  const json::Value physics = addPhysicsLabels(input, blob);
  blob.add("pose_position", "f32", 3, p_pos);
  blob.add("pose_orientation", "f32", 4, p_quat);
  blob.add("pose_tcp", "f32", 3, p_tcp);
  blob.add("pose_epsilon", "f32", 1, p_eps);
  if (fingers > 0) {
    blob.add("pose_ricr", "u32", fingers, p_ricr);
    blob.add("pose_area", "f32", fingers, p_area);
    blob.add("pose_contacts", "u32", fingers, p_contacts);
  }
  if (dofs > 0) blob.add("pose_q_goal", "f32", dofs, p_q);
  blob.add("sample_points", "f32", 3, s_points);
  blob.add("sample_normals", "f32", 3, s_normals);
  // The reachable ICRs' points (format 3): a pose's regions are pose_region[pose_region_first[p] ..],
  // finger after finger (pose_ricr samples each), indices into region_points.
  if (!m.object.region_points.empty() && !p_region.empty()) {
    std::vector<float> r_points;
    for (const auto& q : m.object.region_points)
      for (int a = 0; a < 3; ++a) r_points.push_back(q[a]);
    blob.add("region_points", "f32", 3, r_points);
    blob.add("pose_region_first", "u32", 1, p_region_first);
    blob.add("pose_region", "u32", 1, p_region);
  }
  if (input.mesh) {
    std::vector<float> mv;
    std::vector<std::uint32_t> mf;
    for (const auto& p : input.mesh->vertices)
      for (int a = 0; a < 3; ++a) mv.push_back(p[a]);
    for (const auto& f : input.mesh->faces) {
      for (auto i : f)
        if (i >= input.mesh->vertices.size())
          throw InputError("mesh: face index " + std::to_string(i) + " out of range (" +
                           std::to_string(input.mesh->vertices.size()) + " vertices)");
      mf.insert(mf.end(), f.begin(), f.end());
    }
    blob.add("mesh_vertices", "f32", 3, mv);
    blob.add("mesh_faces", "u32", 3, mf);
  }
  json::Array trajectories;
  for (std::size_t k = 0; k < input.trajectories.size(); ++k) {
    const ViewTrajectory& tr = input.trajectories[k];
    std::vector<float> tcp;
    for (const auto& p : tr.tcp)
      for (int a = 0; a < 3; ++a) tcp.push_back(p[a]);
    const std::string prefix = "trajectory" + std::to_string(k) + "_";
    blob.add(prefix + "t", "f32", 1, tr.t);
    blob.add(prefix + "tcp", "f32", 3, tcp);
    blob.add(prefix + "zone", "u8", 1, tr.zone);
    blob.add(prefix + "target", "i32", 1, tr.target);
    trajectories.emplace_back(json::Object{{"name", tr.name},
                                           {"steps", tr.t.size()},
                                           {"duration", static_cast<double>(tr.t.back())},
                                           {"final_target", static_cast<long long>(tr.target.back())}});
  }

  json::Array finger_names, finger_dofs, provenance;
  for (const auto& f : m.fingers) finger_names.emplace_back(f);
  for (auto d : m.finger_dofs) finger_dofs.emplace_back(d);
  for (const auto& [k, v] : m.provenance) provenance.emplace_back(json::Array{k, v});
  const map::ObjectRecord& o = m.object;
  const json::Value header =
      json::Object{{"format", kViewFormat},
                   {"title", input.map_name},
                   {"grid", json::Object{{"origin", vec(m.origin)},
                                         {"sigma", m.sigma},
                                         {"dims", json::Array{m.dims.nx, m.dims.ny, m.dims.nz}}}},
                   {"valid_voxels", v_eps.size()},
                   {"voxels", m.dims.size()},
                   {"poses", m.poses.size()},
                   {"fingers", finger_names},
                   {"finger_dofs", finger_dofs},
                   {"epsilon_range", json::Array{eps_min, eps_max}},
                   {"ricr_range", json::Array{ricr_min, ricr_max}},
                   {"physics", physics},
                   {"zones", json::Object{{"inscribed", m.zone_inscribed}, {"circumscribed", m.zone_circumscribed}}},
                   {"object", json::Object{{"center_of_mass", vec(o.center_of_mass)},
                                           {"gravity", vec(o.gravity)},
                                           {"bbox_min", vec(o.bbox_min)},
                                           {"bbox_max", vec(o.bbox_max)},
                                           {"cylinder_radius", o.cylinder_radius},
                                           {"torque_scale", o.torque_scale},
                                           {"samples", o.sample_points.size()},
                                           {"mesh", input.mesh.has_value()}}},
                   {"hand", json::Object{{"name", m.hand.name}, {"tcp", vec(m.hand.tcp)}}},
                   {"trajectories", trajectories},
                   {"provenance", provenance},
                   {"arrays", blob.arrays},
                   {"bytes", blob.bytes.size()}};
  return "// graspmap viewer data (" + std::string(kViewFormat) + ", docs/viewer.md): generated, do not edit.\n" +
         "window.GRASPMAP_VIEW = {\"header\": " + header.dump(-1) + ",\n\"data\": \"" + base64(blob.bytes) + "\"};\n";
}

std::vector<std::pair<std::string, std::string>> viewPageFiles() {
  return {{"index.html", std::string(detail::kViewIndexHtml)}, {"viewer.js", std::string(detail::kViewViewerJs)}};
}

std::string defaultThreeJsDirectory() {
  return GRASPMAP_THREE_JS_DIR;
}

std::vector<std::pair<std::string, std::string>> viewFiles(const ViewInput& input, const std::string& three_dir) {
  const std::filesystem::path dir(three_dir);
  auto asset = [&](const std::filesystem::path& rel) {
    const std::filesystem::path p = dir / rel;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec))
      throw InputError(p.string() +
                       ": three.js file not found (install Debian's libjs-three, or give --three-js DIR with "
                       "build/three.min.js and examples/js/controls/OrbitControls.js)");
    return readFile(p.string(), std::size_t{16} << 20);
  };
  std::vector<std::pair<std::string, std::string>> files = viewPageFiles();
  files.emplace_back("data.js", viewData(input));
  files.emplace_back("three.min.js", asset("build/three.min.js"));
  files.emplace_back("OrbitControls.js", asset("examples/js/controls/OrbitControls.js"));
  // three.js is MIT-licensed: its notice travels with the copy (Debian's copyright file, or the
  // LICENSE of an npm package given with --three-js).
  std::string licence =
      "three.min.js and OrbitControls.js: three.js (https://github.com/mrdoob/three.js), MIT licence,\n"
      "copied by graspmap view from " +
      three_dir + ".\n";
  std::error_code ec;
  for (const std::filesystem::path& notice :
       {dir / "LICENSE", std::filesystem::path("/usr/share/doc/libjs-three/copyright")})
    if (std::filesystem::is_regular_file(notice, ec)) {
      licence.append("\n").append(notice.string()).append(":\n\n");  // append: GCC 12's -Wrestrict misfires on "\n" + s
      licence.append(readFile(notice.string(), std::size_t{1} << 20));
      break;
    }
  files.emplace_back("LICENSE-three.txt", licence);
  return files;
}

}  // namespace graspmap::io
