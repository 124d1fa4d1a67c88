#pragma once
/// Loading objects: meshes (PLY, OFF, OBJ with graspmap's own bounded readers, STL with assimp),
/// point clouds (PCD with PCL, PLY without faces with the own reader).
/// Inputs are capped in size and element count and validated,
/// because Debian's assimp 5.2 predates many fuzzing fixes (docs/BUILDING.md).

#include <string>

#include "graspmap/object/object_model.hpp"

namespace graspmap::io {

enum class ObjectFileKind { Mesh, PointCloud };

struct LoadLimits {
  std::size_t max_file_bytes = std::size_t{512} << 20;  ///< 512 MiB
  std::size_t max_vertices = 20'000'000;
  std::size_t max_faces = 40'000'000;
};

/// Mesh or cloud, from the extension and (for PLY) the header's face count.
[[nodiscard]] ObjectFileKind detectObjectKind(const std::string& path, const std::string& bytes);

/// Parses a mesh held in memory; `format` is the extension (obj, stl, ply, off).
[[nodiscard]] object::TriangleMesh parseMesh(const std::string& bytes, const std::string& format,
                                             const std::string& source, const LoadLimits& limits = {});

[[nodiscard]] object::TriangleMesh readMesh(const std::string& path, const LoadLimits& limits = {});
[[nodiscard]] object::PointCloud readCloud(const std::string& path, const LoadLimits& limits = {});

/// Loads a mesh or cloud file and builds its object model. Errors: InputError naming the file.
[[nodiscard]] object::ObjectModel loadObject(const std::string& path, const object::ObjectOptions& options,
                                             const LoadLimits& limits = {});

/// Writes a mesh as OBJ, PLY (ASCII) or STL (binary), chosen by extension, atomically.
void writeMesh(const object::TriangleMesh& mesh, const std::string& path);

}  // namespace graspmap::io
