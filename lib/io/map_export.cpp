#include "graspmap/io/map_export.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "graspmap/core/files.hpp"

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

}  // namespace

std::string mapPly(const map::GraspMap& m, ExportColor color) {
  struct V {
    Eigen::Vector3d c;
    double ricr, eps;
  };
  std::vector<V> vs;
  double max_ricr = 0.0, max_eps = 0.0;
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    if (m.voxel_count[v] == 0) continue;
    double r = 0.0, e = 0.0;
    for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p) {
      double s = 0;
      for (auto x : m.poses[p].ricr_samples) s += x;
      r = std::max(r, s);
      e = std::max(e, static_cast<double>(m.poses[p].epsilon));
    }
    vs.push_back({m.voxelCenter(v), r, e});
    max_ricr = std::max(max_ricr, r);
    max_eps = std::max(max_eps, e);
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

std::string posesCsv(const map::GraspMap& m) {
  std::string out = "i,j,k,x,y,z,qw,qx,qy,qz,epsilon";
  for (const auto& f : m.fingers) out += ",ricr_" + f;
  for (const auto& f : m.fingers) out += ",area_" + f;
  for (std::size_t f = 0; f < m.fingers.size(); ++f)
    for (std::uint32_t k = 0; k < m.finger_dofs[f]; ++k) out += ",q_" + m.fingers[f] + "_" + std::to_string(k);
  for (const auto& f : m.fingers)
    out += ",contact_" + f + ",cx_" + f + ",cy_" + f + ",cz_" + f + ",cnx_" + f + ",cny_" + f + ",cnz_" + f;
  out += ",pose,tcp_x,tcp_y,tcp_z\n";
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    const auto ijk = m.dims.ijk(v);
    for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p) {
      const auto& r = m.poses[p];
      out += std::to_string(ijk[0]) + "," + std::to_string(ijk[1]) + "," + std::to_string(ijk[2]);
      for (float x : {r.position.x(), r.position.y(), r.position.z(), r.orientation.w(), r.orientation.x(),
                      r.orientation.y(), r.orientation.z(), r.epsilon})
        out += fmt(",%.9g", x);
      for (auto s : r.ricr_samples) out += "," + std::to_string(s);
      for (auto a : r.ricr_area) out += fmt(",%.9g", a);
      for (auto q : r.q_goal) out += fmt(",%.9g", q);
      for (auto c : r.contacts) {
        out += "," + std::to_string(c);
        const Eigen::Vector3f& cp = m.object.sample_points[c];
        const Eigen::Vector3f& cn = m.object.sample_normals[c];
        for (float x : {cp.x(), cp.y(), cp.z(), cn.x(), cn.y(), cn.z()}) out += fmt(",%.9g", x);
      }
      const Eigen::Vector3d tcp = m.poseTcp(p);
      out += "," + std::to_string(p) + fmt(",%.9g", tcp.x()) + fmt(",%.9g", tcp.y()) + fmt(",%.9g", tcp.z());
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
      out += "," + std::to_string(b[0]) + "," + std::to_string(b[1]) + "," + std::to_string(b[2]) +
             fmt(",%.9g", m.nearest_distance[v]);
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

DiffResult diffMaps(const map::GraspMap& a, const map::GraspMap& b, const DiffOptions& opt) {
  DiffResult r;
  auto add = [&](const std::string& what, const std::string& where, json::Value va, json::Value vb) {
    r.equal = false;
    ++r.differences;
    if (r.details.size() < 20)
      r.details.emplace_back(
          json::Object{{"what", what}, {"where", where}, {"a", std::move(va)}, {"b", std::move(vb)}});
  };
  if (a.dims.nx != b.dims.nx || a.dims.ny != b.dims.ny || a.dims.nz != b.dims.nz) {
    add("grid", "dims", json::Array{a.dims.nx, a.dims.ny, a.dims.nz}, json::Array{b.dims.nx, b.dims.ny, b.dims.nz});
    return r;  // nothing else is comparable voxel by voxel
  }
  if (a.sigma != b.sigma) add("grid", "sigma", a.sigma, b.sigma);
  if (a.origin != b.origin)
    add("grid", "origin", json::Array{a.origin.x(), a.origin.y(), a.origin.z()},
        json::Array{b.origin.x(), b.origin.y(), b.origin.z()});
  if (a.fingers != b.fingers || a.finger_dofs != b.finger_dofs)
    add("fingers", "fingers", static_cast<long long>(a.fingers.size()), static_cast<long long>(b.fingers.size()));
  const auto tolv = opt.tolerance_value;
  for (std::size_t v = 0; v < a.dims.size(); ++v) {
    const auto ijk = a.dims.ijk(v);
    const std::string where =
        "voxel (" + std::to_string(ijk[0]) + "," + std::to_string(ijk[1]) + "," + std::to_string(ijk[2]) + ")";
    if (a.voxel_count[v] != b.voxel_count[v]) {
      add("pose count", where, static_cast<long long>(a.voxel_count[v]), static_cast<long long>(b.voxel_count[v]));
    } else {
      for (std::uint32_t k = 0; k < a.voxel_count[v]; ++k) {
        const auto& pa = a.poses[a.voxel_first[v] + k];
        const auto& pb = b.poses[b.voxel_first[v] + k];
        const std::string pw = where + " pose " + std::to_string(k);
        if (std::abs(pa.epsilon - pb.epsilon) > opt.tolerance_epsilon) add("epsilon", pw, pa.epsilon, pb.epsilon);
        if ((pa.orientation.coeffs() - pb.orientation.coeffs()).cwiseAbs().maxCoeff() > tolv ||
            (pa.position - pb.position).cwiseAbs().maxCoeff() > tolv) {
          add("pose", pw, "differs", "differs");
        }
        if (pa.ricr_samples != pb.ricr_samples)
          add("ricr_samples", pw, static_cast<long long>(pa.ricr_samples.empty() ? 0 : pa.ricr_samples[0]),
              static_cast<long long>(pb.ricr_samples.empty() ? 0 : pb.ricr_samples[0]));
        bool qdiff = pa.q_goal.size() != pb.q_goal.size() || pa.ricr_area.size() != pb.ricr_area.size();
        for (std::size_t i = 0; !qdiff && i < pa.q_goal.size(); ++i)
          qdiff = std::abs(pa.q_goal[i] - pb.q_goal[i]) > tolv;
        for (std::size_t i = 0; !qdiff && i < pa.ricr_area.size(); ++i)
          qdiff = std::abs(pa.ricr_area[i] - pb.ricr_area[i]) > tolv;
        if (qdiff) add("q_goal or region area", pw, "differs", "differs");
      }
    }
    if (a.nearest[v] != b.nearest[v] && a.nearest_distance[v] != b.nearest_distance[v]) {
      add("nearest distance", where, a.nearest_distance[v], b.nearest_distance[v]);
    }
  }
  if (!(a.object == b.object)) add("object", "object record", "differs", "differs");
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
