#include "graspmap/io/map_export.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <type_traits>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"
#include "graspmap/io/physics_report.hpp"

namespace graspmap::io {

namespace {

std::array<unsigned char, 3> ramp(double t) {  // blue -> cyan -> green -> yellow -> red
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4.0 * t - 3.0), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4.0 * t - 2.0), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4.0 * t - 1.0), 0.0, 1.0);
  return {static_cast<unsigned char>(255 * r), static_cast<unsigned char>(255 * g),
          static_cast<unsigned char>(255 * b)};
}

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// Not within `tol`: NaN differs from every value, NaN included (equal infinities do not differ).
bool differs(double x, double y, double tol) {
  return !(x == y) && !(std::abs(x - y) <= tol);
}

/// Sequences of numbers (Eigen vectors, std::vector): a different length or any element that differs.
template <typename A, typename B>
bool differs(const A& x, const B& y, double tol) {
  if (static_cast<std::size_t>(x.size()) != static_cast<std::size_t>(y.size())) return true;
  for (std::size_t k = 0; k < static_cast<std::size_t>(x.size()); ++k)
    if (differs(static_cast<double>(x[k]), static_cast<double>(y[k]), tol)) return true;
  return false;
}

template <typename A>
json::Array toJson(const A& x) {
  json::Array out;
  for (std::size_t k = 0; k < static_cast<std::size_t>(x.size()); ++k) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(x[0])>>) {
      out.emplace_back(static_cast<double>(x[k]));
    } else {
      out.emplace_back(x[k]);
    }
  }
  return out;
}

}  // namespace

std::vector<VoxelBest> bestPerValidVoxel(const map::GraspMap& m) {
  std::vector<VoxelBest> out;
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    if (m.voxel_count[v] == 0) continue;
    VoxelBest b;
    b.voxel = v;
    for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p) {
      double s = 0;
      for (auto x : m.poses[p].ricr_samples) s += x;
      b.ricr = std::max(b.ricr, s);
      b.epsilon = std::max(b.epsilon, static_cast<double>(m.poses[p].epsilon));
    }
    out.push_back(b);
  }
  return out;
}

std::string mapPly(const map::GraspMap& m, ExportColor color) {
  struct V {
    Eigen::Vector3d c;
    double ricr, eps;
  };
  std::vector<V> vs;
  double max_ricr = 0.0, max_eps = 0.0;
  for (const VoxelBest& b : bestPerValidVoxel(m)) {
    vs.push_back({m.voxelCenter(b.voxel), b.ricr, b.epsilon});
    max_ricr = std::max(max_ricr, b.ricr);
    max_eps = std::max(max_eps, b.epsilon);
  }
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment graspmap valid voxels coloured by " +
      std::string(color == ExportColor::Ricr ? "reachable ICR size" : "grasp quality epsilon") +
      " of the best pose\nelement vertex " + std::to_string(vs.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nproperty float quality\nproperty float scalar_ricr\nproperty float scalar_epsilon\n"
      "end_header\n";
  for (const auto& v : vs) {
    const float xyz[3] = {static_cast<float>(v.c.x()), static_cast<float>(v.c.y()), static_cast<float>(v.c.z())};
    out.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    const double t =
        color == ExportColor::Ricr ? (max_ricr > 0 ? v.ricr / max_ricr : 0) : (max_eps > 0 ? v.eps / max_eps : 0);
    const auto rgb = ramp(t);
    out.append(reinterpret_cast<const char*>(rgb.data()), 3);
    const float q[3] = {static_cast<float>(color == ExportColor::Ricr ? v.ricr : v.eps), static_cast<float>(v.ricr),
                        static_cast<float>(v.eps)};
    out.append(reinterpret_cast<const char*>(q), sizeof q);
  }
  return out;
}

std::string posesCsv(const map::GraspMap& m, const map::PhysicsResults* physics) {
  std::string out = "i,j,k,x,y,z,qw,qx,qy,qz,epsilon";
  // Column names hold the finger names: each one a CSV field of its own (a name with a comma or a
  // newline is quoted, RFC 4180).
  const auto column = [&](const std::string& name) {
    out += ',';
    out += csvField(name);
  };
  for (const auto& f : m.fingers) column("ricr_" + f);
  for (const auto& f : m.fingers) column("area_" + f);
  for (std::size_t f = 0; f < m.fingers.size(); ++f)
    for (std::uint32_t k = 0; k < m.finger_dofs[f]; ++k) column("q_" + m.fingers[f] + "_" + std::to_string(k));
  for (const auto& f : m.fingers)
    for (const char* c : {"contact_", "cx_", "cy_", "cz_", "cnx_", "cny_", "cnz_"}) column(std::string(c).append(f));
  out += ",pose,tcp_x,tcp_y,tcp_z";
  if (physics) out += physicsCsvColumns(*physics, 0, true);
  out += "\n";
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    const auto ijk = m.dims.ijk(v);
    for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p) {
      const auto& r = m.poses[p];
      out += std::to_string(ijk[0]) + "," + std::to_string(ijk[1]) + "," + std::to_string(ijk[2]);
      for (float x : {r.position.x(), r.position.y(), r.position.z(), r.orientation.w(), r.orientation.x(),
                      r.orientation.y(), r.orientation.z(), r.epsilon})
        out += fmt(",%.9g", x);
      for (auto s : r.ricr_samples) out.append(",").append(std::to_string(s));  // append: GCC 12 -Wrestrict
      for (auto a : r.ricr_area) out += fmt(",%.9g", a);
      for (auto q : r.q_goal) out += fmt(",%.9g", q);
      for (auto c : r.contacts) {
        out.append(",").append(std::to_string(c));
        const Eigen::Vector3f& cp = m.object.sample_points[c];
        const Eigen::Vector3f& cn = m.object.sample_normals[c];
        for (float x : {cp.x(), cp.y(), cp.z(), cn.x(), cn.y(), cn.z()}) out += fmt(",%.9g", x);
      }
      const Eigen::Vector3d tcp = m.poseTcp(p);
      out.append(",").append(std::to_string(p));
      out += fmt(",%.9g", tcp.x()) + fmt(",%.9g", tcp.y()) + fmt(",%.9g", tcp.z());
      if (physics) out += physicsCsvColumns(*physics, p, false);
      out += "\n";
    }
  }
  return out;
}

std::string voxelsCsv(const map::GraspMap& m) {
  std::string out = "i,j,k,valid,ni,nj,nk,distance\n";
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    const auto a = m.dims.ijk(v);
    out += std::to_string(a[0]) + "," + std::to_string(a[1]) + "," + std::to_string(a[2]) + "," +
           (m.voxel_count[v] > 0 ? "1" : "0");
    if (m.nearest[v] >= 0) {
      const auto b = m.dims.ijk(static_cast<std::size_t>(m.nearest[v]));
      for (int k = 0; k < 3; ++k) out.append(",").append(std::to_string(b[k]));  // append: GCC 12 -Wrestrict
      out += fmt(",%.9g", m.nearest_distance[v]);
    } else {
      out += ",-1,-1,-1,-1";
    }
    out += "\n";
  }
  return out;
}

void writeMapPly(const map::GraspMap& m, ExportColor color, const std::string& path) {
  writeFileAtomic(path, mapPly(m, color));
}

void writePosesCsv(const map::GraspMap& m, const std::string& path) {
  writeFileAtomic(path, posesCsv(m));
}

void writeVoxelsCsv(const map::GraspMap& m, const std::string& path) {
  writeFileAtomic(path, voxelsCsv(m));
}

void DiffOptions::validate() const {
  if (!(tolerance_epsilon >= 0.0)) {
    throw InputError("diff.tolerance_epsilon = " + numberText(tolerance_epsilon) + ": must be >= 0");
  }
  if (!(tolerance_value >= 0.0)) {
    throw InputError("diff.tolerance_value = " + numberText(tolerance_value) + ": must be >= 0");
  }
}

DiffResult diffMaps(const map::GraspMap& a, const map::GraspMap& b, const DiffOptions& opt) {
  opt.validate();
  DiffResult r;
  auto add = [&](const std::string& what, const std::string& where, json::Value va, json::Value vb) {
    r.equal = false;
    ++r.differences;
    if (r.details.size() < 20)
      r.details.emplace_back(
          json::Object{{"what", what}, {"where", where}, {"a", std::move(va)}, {"b", std::move(vb)}});
  };
  const double tolv = opt.tolerance_value;
  // Scalars and sequences of numbers (Eigen vectors, std::vector): a difference is anything not
  // within the tolerance, so NaN differs from every value, NaN included.
  auto num = [&](const std::string& what, const std::string& where, double x, double y, double tol) {
    if (differs(x, y, tol)) add(what, where, x, y);
  };
  auto seq = [&](const std::string& what, const std::string& where, const auto& x, const auto& y, double tol) {
    if (differs(x, y, tol)) add(what, where, toJson(x), toJson(y));
  };
  if (a.dims.nx != b.dims.nx || a.dims.ny != b.dims.ny || a.dims.nz != b.dims.nz) {
    add("grid", "dims", json::Array{a.dims.nx, a.dims.ny, a.dims.nz}, json::Array{b.dims.nx, b.dims.ny, b.dims.nz});
    return r;  // nothing else is comparable voxel by voxel
  }
  if (a.voxel_count.size() != a.dims.size() || b.voxel_count.size() != b.dims.size()) {
    add("grid", "per-voxel arrays", static_cast<long long>(a.voxel_count.size()),
        static_cast<long long>(b.voxel_count.size()));
    return r;
  }
  num("grid", "sigma", a.sigma, b.sigma, 0.0);
  seq("grid", "origin", a.origin, b.origin, 0.0);
  if (a.fingers != b.fingers) add("fingers", "names", toJson(a.fingers), toJson(b.fingers));
  if (a.finger_dofs != b.finger_dofs) add("fingers", "dofs", toJson(a.finger_dofs), toJson(b.finger_dofs));
  num("zones", "zone_inscribed", a.zone_inscribed, b.zone_inscribed, tolv);
  num("zones", "zone_circumscribed", a.zone_circumscribed, b.zone_circumscribed, tolv);
  for (std::size_t v = 0; v < a.dims.size(); ++v) {
    const auto ijk = a.dims.ijk(v);
    const std::string where =
        "voxel (" + std::to_string(ijk[0]) + "," + std::to_string(ijk[1]) + "," + std::to_string(ijk[2]) + ")";
    if (a.voxel_count[v] != b.voxel_count[v]) {
      add("pose count", where, static_cast<long long>(a.voxel_count[v]), static_cast<long long>(b.voxel_count[v]));
    } else if (a.voxel_count[v] == 0) {
      // A valid voxel's first pose follows from the counts before it (contiguity); an empty one's is stored as is.
      if (a.voxel_first[v] != b.voxel_first[v])
        add("first pose", where, static_cast<long long>(a.voxel_first[v]), static_cast<long long>(b.voxel_first[v]));
    } else {
      for (std::uint32_t k = 0; k < a.voxel_count[v]; ++k) {
        const auto& pa = a.poses[a.voxel_first[v] + k];
        const auto& pb = b.poses[b.voxel_first[v] + k];
        const std::string pw = where + " pose " + std::to_string(k);
        const Eigen::Vector4f qa(pa.orientation.w(), pa.orientation.x(), pa.orientation.y(), pa.orientation.z());
        const Eigen::Vector4f qb(pb.orientation.w(), pb.orientation.x(), pb.orientation.y(), pb.orientation.z());
        seq("orientation", pw, qa, qb, tolv);
        seq("position", pw, pa.position, pb.position, tolv);
        num("epsilon", pw, pa.epsilon, pb.epsilon, opt.tolerance_epsilon);
        seq("ricr_samples", pw, pa.ricr_samples, pb.ricr_samples, 0.0);
        seq("ricr_area", pw, pa.ricr_area, pb.ricr_area, tolv);
        seq("q_goal", pw, pa.q_goal, pb.q_goal, tolv);
        seq("contacts", pw, pa.contacts, pb.contacts, 0.0);
        if (pa.region != pb.region) add("region", pw, toJson(pa.region), toJson(pb.region));
      }
    }
    if (a.nearest[v] != b.nearest[v]) add("nearest", where, a.nearest[v], b.nearest[v]);
    num("nearest distance", where, a.nearest_distance[v], b.nearest_distance[v], tolv);
  }
  const map::ObjectRecord &oa = a.object, &ob = b.object;
  seq("object", "center_of_mass", oa.center_of_mass, ob.center_of_mass, tolv);
  seq("object", "gravity", oa.gravity, ob.gravity, tolv);
  num("object", "cylinder_radius", oa.cylinder_radius, ob.cylinder_radius, tolv);
  num("object", "cylinder_h_top", oa.cylinder_h_top, ob.cylinder_h_top, tolv);
  num("object", "cylinder_h_bottom", oa.cylinder_h_bottom, ob.cylinder_h_bottom, tolv);
  seq("object", "bbox_min", oa.bbox_min, ob.bbox_min, tolv);
  seq("object", "bbox_max", oa.bbox_max, ob.bbox_max, tolv);
  num("object", "torque_scale", oa.torque_scale, ob.torque_scale, tolv);
  if (oa.sample_points.size() != ob.sample_points.size() || oa.sample_normals.size() != ob.sample_normals.size()) {
    add("object", "sample count", static_cast<long long>(oa.sample_points.size()),
        static_cast<long long>(ob.sample_points.size()));
  } else {
    for (std::size_t i = 0; i < oa.sample_points.size(); ++i) {
      seq("object", "sample " + std::to_string(i) + " point", oa.sample_points[i], ob.sample_points[i], tolv);
      seq("object", "sample " + std::to_string(i) + " normal", oa.sample_normals[i], ob.sample_normals[i], tolv);
    }
  }
  if (oa.region_points.size() != ob.region_points.size()) {
    add("object", "region surface count", static_cast<long long>(oa.region_points.size()),
        static_cast<long long>(ob.region_points.size()));
  } else {
    for (std::size_t i = 0; i < oa.region_points.size(); ++i) {
      seq("object", "region sample " + std::to_string(i) + " point", oa.region_points[i], ob.region_points[i], tolv);
      seq("object", "region sample " + std::to_string(i) + " normal", oa.region_normals[i], ob.region_normals[i], tolv);
    }
  }
  if (a.hand.name != b.hand.name) add("hand", "name", a.hand.name, b.hand.name);
  seq("hand", "tcp", a.hand.tcp, b.hand.tcp, tolv);
  if (a.hand.proxy_spheres.size() != b.hand.proxy_spheres.size()) {
    add("hand", "proxy sphere count", static_cast<long long>(a.hand.proxy_spheres.size()),
        static_cast<long long>(b.hand.proxy_spheres.size()));
  } else {
    for (std::size_t i = 0; i < a.hand.proxy_spheres.size(); ++i)
      seq("hand", "proxy sphere " + std::to_string(i), a.hand.proxy_spheres[i], b.hand.proxy_spheres[i], tolv);
  }
  if (!opt.ignore_provenance) {
    std::map<std::string, std::string> pa(a.provenance.begin(), a.provenance.end()),
        pb(b.provenance.begin(), b.provenance.end());
    for (const auto& [k, v] : pa) {
      if (k == "tool.version") continue;
      auto it = pb.find(k);
      if (it == pb.end())
        add("provenance", k, v, nullptr);
      else if (it->second != v)
        add("provenance", k, v, it->second);
    }
    for (const auto& [k, v] : pb)
      if (k != "tool.version" && !pa.count(k)) add("provenance", k, nullptr, v);
  }
  return r;
}

}  // namespace graspmap::io
