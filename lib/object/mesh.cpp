#include "graspmap/object/mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>
#include <string>
#include <unordered_map>

#include "graspmap/core/error.hpp"
#include "graspmap/core/geometry.hpp"

namespace graspmap::object {

void validateMesh(const TriangleMesh& mesh, const std::string& source) {
  if (mesh.vertices.empty() || mesh.faces.empty()) {
    throw InputError(source + ": empty mesh (" + std::to_string(mesh.vertices.size()) + " vertices, " +
                     std::to_string(mesh.faces.size()) + " faces)");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      throw InputError(source + ": vertex " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");
    }
  }
  bool any_area = false;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (const std::uint32_t idx : mesh.faces[f]) {
      if (idx >= mesh.vertices.size()) {
        throw InputError(source + ": face " + std::to_string(f) + " references vertex " + std::to_string(idx) +
                         " of " + std::to_string(mesh.vertices.size()));
      }
    }
    if (!any_area && faceGeometry(mesh, f).area > 0.0) any_area = true;
  }
  if (!any_area) throw InputError(source + ": every face has zero area");
}

namespace {
struct VecHash {
  std::size_t operator()(const Eigen::Vector3d& v) const {
    std::size_t h = 1469598103934665603ull;
    for (int k = 0; k < 3; ++k) {
      double d = v[k] == 0.0 ? 0.0 : v[k];  // +0 and -0 weld together
      std::uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};
struct VecEq {
  bool operator()(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const { return a == b; }
};
}  // namespace

TriangleMesh removeDegenerateFaces(const TriangleMesh& mesh) {
  TriangleMesh out;
  out.faces.reserve(mesh.faces.size());
  std::vector<std::int64_t> used(mesh.vertices.size(), -1);
  for (const auto& f : mesh.faces) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    std::array<std::uint32_t, 3> g{};
    for (int k = 0; k < 3; ++k) {
      if (used[f[k]] < 0) {
        used[f[k]] = static_cast<std::int64_t>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[f[k]]);
      }
      g[k] = static_cast<std::uint32_t>(used[f[k]]);
    }
    out.faces.push_back(g);
  }
  return out;
}

TriangleMesh weldVertices(const TriangleMesh& mesh) {
  TriangleMesh out;
  std::unordered_map<Eigen::Vector3d, std::uint32_t, VecHash, VecEq> index;
  index.reserve(mesh.vertices.size());
  std::vector<std::uint32_t> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    auto [it, fresh] = index.try_emplace(mesh.vertices[i], static_cast<std::uint32_t>(out.vertices.size()));
    if (fresh) out.vertices.push_back(mesh.vertices[i]);
    remap[i] = it->second;
  }
  out.faces.reserve(mesh.faces.size());
  for (const auto& f : mesh.faces) {
    const std::array<std::uint32_t, 3> g{remap[f[0]], remap[f[1]], remap[f[2]]};
    out.faces.push_back(g);
  }
  return removeDegenerateFaces(out);
}

MeshTopology analyseTopology(const TriangleMesh& mesh) {
  MeshTopology t;
  t.vertices = mesh.vertices.size();
  t.faces = mesh.faces.size();
  // Undirected edge -> (count, directed balance).
  struct EdgeInfo {
    int count = 0;
    int forward = 0;  // traversals lo->hi
  };
  std::unordered_map<std::uint64_t, EdgeInfo> edges;
  edges.reserve(mesh.faces.size() * 2);
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = f[k], b = f[(k + 1) % 3];
      const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
      EdgeInfo& e = edges[(lo << 32) | hi];
      ++e.count;
      if (a < b) ++e.forward;
    }
  }
  for (const auto& [key, e] : edges) {
    if (e.count == 1) ++t.boundary_edges;
    else if (e.count > 2) ++t.non_manifold_edges;
    else if (e.forward != 1) ++t.inconsistent_edges;
  }
  // Components by union-find over vertices of faces.
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  for (const auto& f : mesh.faces) {
    const auto r0 = find(f[0]);
    for (int k = 1; k < 3; ++k) {
      const auto rk = find(f[k]);
      if (rk != r0) parent[rk] = r0;
    }
  }
  std::vector<char> is_root(mesh.vertices.size(), 0);
  for (const auto& f : mesh.faces) is_root[find(f[0])] = 1;
  t.components = static_cast<std::size_t>(std::count(is_root.begin(), is_root.end(), 1));
  return t;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, double scale) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = scale * (R * v) + t;
  return out;
}

void flipFaces(TriangleMesh& mesh) {
  for (auto& f : mesh.faces) std::swap(f[1], f[2]);
}

FaceGeometry faceGeometry(const TriangleMesh& mesh, std::size_t f) {
  const auto& F = mesh.faces[f];
  const Eigen::Vector3d c =
      (mesh.vertices[F[1]] - mesh.vertices[F[0]]).cross(mesh.vertices[F[2]] - mesh.vertices[F[0]]);
  const double n = c.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return {Eigen::Vector3d::Zero(), 0.0};
  return {c / n, 0.5 * n};
}

TriangleMesh makeBox(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (const Eigen::Vector3d& corner : boxCorners(-h, h)) m.vertices.push_back(corner);
  // Quads (outward CCW), split into triangles.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[1]), static_cast<std::uint32_t>(q[2])});
    m.faces.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[2]), static_cast<std::uint32_t>(q[3])});
  }
  return m;
}

TriangleMesh makeCylinder(double radius, double height, int segments) {
  TriangleMesh m;
  const double h = 0.5 * height;
  const auto n = static_cast<std::uint32_t>(segments);
  for (std::uint32_t i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), -h);
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
  }
  const std::uint32_t cb = 2 * n, ct = 2 * n + 1;
  m.vertices.emplace_back(0.0, 0.0, -h);
  m.vertices.emplace_back(0.0, 0.0, h);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    m.faces.push_back({i, j, n + j});
    m.faces.push_back({i, n + j, n + i});
    m.faces.push_back({cb, j, i});
    m.faces.push_back({ct, n + i, n + j});
  }
  return m;
}

TriangleMesh makeSphere(double radius, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  const double raw[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                             {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& r : raw) m.vertices.push_back(Eigen::Vector3d(r[0], r[1], r[2]).normalized());
  m.faces = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
             {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<std::uint64_t, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const auto idx = static_cast<std::uint32_t>(m.vertices.size());
      m.vertices.push_back((m.vertices[a] + m.vertices[b]).normalized());
      mid.emplace(key, idx);
      return idx;
    };
    std::vector<std::array<std::uint32_t, 3>> faces;
    faces.reserve(m.faces.size() * 4);
    for (const auto& f : m.faces) {
      const auto a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      faces.push_back({f[0], a, c});
      faces.push_back({f[1], b, a});
      faces.push_back({f[2], c, b});
      faces.push_back({a, b, c});
    }
    m.faces = std::move(faces);
  }
  for (auto& v : m.vertices) v *= radius;
  return m;
}

}  // namespace graspmap::object
