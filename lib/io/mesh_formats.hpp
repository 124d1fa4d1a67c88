#pragma once
/// graspmap's own bounded readers for the small mesh formats (PLY, OFF, OBJ). Private to the io
/// library. Every count a header declares is checked against the bytes that are left before
/// anything is allocated, every index against the vertex count, every number for syntax; the
/// readers never trust the file and never read past its end (docs/object-model.md).

#include <string>
#include <vector>

#include "graspmap/io/object_io.hpp"
#include "graspmap/object/mesh.hpp"
#include "graspmap/object/point_cloud.hpp"

namespace graspmap::io::detail {

/// What a PLY file holds: vertices (x, y, z), optional vertex normals (nx/ny/nz or
/// normal_x/normal_y/normal_z), and faces (fan-triangulated polygons).
struct PlyContent {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3d> normals;  ///< empty when the vertex element has no normals
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::size_t declared_faces = 0;  ///< the face element's count (0: a point cloud)
};

/// Face element count declared by a PLY header (0 when there is none). Throws InputError for a
/// header that cannot be parsed.
[[nodiscard]] std::size_t plyDeclaredFaces(const std::string& bytes, const std::string& source);

[[nodiscard]] PlyContent parsePly(const std::string& bytes, const std::string& source, const LoadLimits& limits);
[[nodiscard]] object::TriangleMesh parseOff(const std::string& bytes, const std::string& source,
                                            const LoadLimits& limits);
[[nodiscard]] object::TriangleMesh parseObj(const std::string& bytes, const std::string& source,
                                            const LoadLimits& limits);

}  // namespace graspmap::io::detail
