#pragma once
/// Triangle meshes in the object frame (metres) and their topology.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace graspmap::object {

/// An indexed triangle mesh. Faces are counter-clockwise seen from outside (outward normals)
/// when the mesh is a consistently oriented closed surface.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

/// Topology of a mesh after welding identical vertices.
struct MeshTopology {
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t boundary_edges = 0;      ///< edges used by one face only
  std::size_t non_manifold_edges = 0;  ///< edges used by more than two faces
  std::size_t inconsistent_edges = 0;  ///< two faces traverse the edge in the same direction
  std::size_t components = 0;          ///< connected components (faces sharing a vertex)
  /// Closed, edge-manifold and consistently oriented: the mesh bounds a solid.
  [[nodiscard]] bool watertight() const {
    return faces > 0 && boundary_edges == 0 && non_manifold_edges == 0 && inconsistent_edges == 0;
  }
};

/// Checks what every consumer of a mesh relies on: at least one face, finite coordinates, face
/// indices in range, and at least one face of non-zero area. Throws InputError naming `source`.
void validateMesh(const TriangleMesh& mesh, const std::string& source);

/// Merges vertices with bit-identical coordinates (for triangle soups such as STL), drops faces
/// that become degenerate (repeated index) and unused vertices. Deterministic: first-occurrence
/// order.
[[nodiscard]] TriangleMesh weldVertices(const TriangleMesh& mesh);

/// Drops faces with a repeated vertex index and vertices no face uses; keeps zero-area faces
/// of distinct vertices (they keep a closed mesh closed and add nothing to its integrals).
[[nodiscard]] TriangleMesh removeDegenerateFaces(const TriangleMesh& mesh);

[[nodiscard]] MeshTopology analyseTopology(const TriangleMesh& mesh);

/// Rigid transform and uniform scale of all vertices: v' = s R v + t.
[[nodiscard]] TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& R,
                                       const Eigen::Vector3d& t, double scale = 1.0);

/// Reverses the orientation of every face.
void flipFaces(TriangleMesh& mesh);

/// Unit normal and area of face f (area 0 and a zero normal for a degenerate face).
struct FaceGeometry {
  Eigen::Vector3d normal;
  double area;
};
[[nodiscard]] FaceGeometry faceGeometry(const TriangleMesh& mesh, std::size_t f);

/// Closed-form primitives, outward oriented, centred at the origin (cylinder axis along z).
[[nodiscard]] TriangleMesh makeBox(const Eigen::Vector3d& size);
[[nodiscard]] TriangleMesh makeCylinder(double radius, double height, int segments = 64);
/// Icosphere (subdivided icosahedron, vertices on the sphere).
[[nodiscard]] TriangleMesh makeSphere(double radius, int subdivisions = 4);

}  // namespace graspmap::object
