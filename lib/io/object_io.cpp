#include "graspmap/io/object_io.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "mesh_formats.hpp"

namespace graspmap::io {

ObjectFileKind detectObjectKind(const std::string& path, const std::string& bytes) {
  const std::string ext = extension(path);
  if (ext == "pcd") return ObjectFileKind::PointCloud;
  if (ext == "ply") {
    return detail::plyDeclaredFaces(bytes, path) > 0 ? ObjectFileKind::Mesh : ObjectFileKind::PointCloud;
  }
  if (ext == "obj" || ext == "stl" || ext == "off") return ObjectFileKind::Mesh;
  throw InputError(path + ": unsupported object format '" + ext + "' (meshes: obj, stl, ply, off; clouds: pcd, ply)");
}

object::TriangleMesh readMesh(const std::string& path, const LoadLimits& limits) {
  const std::string bytes = readFile(path, limits.max_file_bytes);
  return parseMesh(bytes, extension(path), path, limits);
}

object::ObjectModel loadObject(const std::string& path, const object::ObjectOptions& options,
                               const LoadLimits& limits) {
  options.validate();
  const std::string bytes = readFile(path, limits.max_file_bytes);
  if (bytes.empty()) throw InputError(path + ": empty file");
  if (detectObjectKind(path, bytes) == ObjectFileKind::Mesh) {
    return object::buildObjectModel(parseMesh(bytes, extension(path), path, limits), path, options);
  }
  return object::buildObjectModel(readCloud(path, limits), path, options);
}

void writeMesh(const object::TriangleMesh& mesh, const std::string& path) {
  const std::string ext = extension(path);
  std::string out;
  char buf[128];
  if (ext == "obj") {
    out += "# written by graspmap\n";
    for (const auto& v : mesh.vertices) {
      std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
      out += buf;
    }
    for (const auto& f : mesh.faces) {
      std::snprintf(buf, sizeof buf, "f %u %u %u\n", f[0] + 1, f[1] + 1, f[2] + 1);
      out += buf;
    }
  } else if (ext == "ply") {
    out += "ply\nformat ascii 1.0\ncomment written by graspmap\nelement vertex " +
           std::to_string(mesh.vertices.size()) +
           "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
           std::to_string(mesh.faces.size()) + "\nproperty list uchar uint vertex_indices\nend_header\n";
    for (const auto& v : mesh.vertices) {
      std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g\n", v.x(), v.y(), v.z());
      out += buf;
    }
    for (const auto& f : mesh.faces) {
      std::snprintf(buf, sizeof buf, "3 %u %u %u\n", f[0], f[1], f[2]);
      out += buf;
    }
  } else if (ext == "stl") {
    out.assign(80, '\0');
    const char tag[] = "binary STL written by graspmap";
    std::memcpy(out.data(), tag, sizeof tag - 1);
    const auto n = static_cast<std::uint32_t>(mesh.faces.size());
    out.append(reinterpret_cast<const char*>(&n), 4);
    for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
      const object::FaceGeometry g = object::faceGeometry(mesh, f);
      float vals[12];
      for (int k = 0; k < 3; ++k) vals[k] = static_cast<float>(g.normal[k]);
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) vals[3 + 3 * c + k] = static_cast<float>(mesh.vertices[mesh.faces[f][c]][k]);
      out.append(reinterpret_cast<const char*>(vals), sizeof vals);
      out.append(2, '\0');
    }
  } else {
    throw InputError(path + ": cannot write mesh format '" + ext + "' (obj, ply, stl)");
  }
  writeFileAtomic(path, out);
}

}  // namespace graspmap::io
