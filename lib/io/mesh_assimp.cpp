// assimp is included here only, and reads STL only: PLY, OFF and OBJ have graspmap's own bounded
// readers (mesh_formats.cpp), since Debian's assimp 5.2 crashes or aborts on truncated PLY files.
#include <assimp/BaseImporter.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/io/object_io.hpp"
#include "mesh_formats.hpp"

namespace graspmap::io {

namespace {

bool supportedMeshFormat(const std::string& f) {
  return f == "obj" || f == "stl" || f == "ply" || f == "off";
}

/// Text formats must look like text: no NUL bytes and mostly printable characters in the head.
void requireText(const std::string& bytes, const std::string& source, const std::string& format) {
  const std::size_t n = std::min<std::size_t>(bytes.size(), 65536);
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (c == 0) throw InputError(source + ": not a text " + format + " file (contains NUL bytes)");
    if (c < 0x09 || (c > 0x0d && c < 0x20)) ++bad;
  }
  if (bad * 20 > n) throw InputError(source + ": not a text " + format + " file (binary content)");
}
/// STL through assimp; a binary file's size must match its declared face count first.
object::TriangleMesh parseStl(const std::string& bytes, const std::string& source, const LoadLimits& limits) {
  const std::string format = "stl";
  const bool ascii = bytes.compare(0, 5, "solid") == 0 && bytes.find("facet") != std::string::npos;
  if (!ascii) {
    if (bytes.size() < 84)
      throw InputError(source + ": truncated binary STL (" + std::to_string(bytes.size()) + " bytes)");
    std::uint32_t n = 0;
    std::memcpy(&n, bytes.data() + 80, 4);
    if (n > limits.max_faces)
      throw InputError(source + ": binary STL declares " + std::to_string(n) + " faces (limit exceeded)");
    if (84 + 50ull * n != bytes.size()) {
      throw InputError(source + ": binary STL size " + std::to_string(bytes.size()) + " does not match its " +
                       std::to_string(n) + " declared faces (corrupt or truncated)");
    }
  }

  Assimp::Importer importer;
  // Only the importer of the requested format stays registered: assimp's fallback of trying
  // every other importer on a file that its own importer rejects is exactly the attack surface
  // that Debian's assimp 5.2 has not been fuzzed for.
  Assimp::BaseImporter* keep = importer.GetImporter(format.c_str());
  if (keep == nullptr) throw InputError(source + ": this assimp build has no " + format + " importer");
  std::vector<Assimp::BaseImporter*> others;
  for (std::size_t i = 0; i < importer.GetImporterCount(); ++i) {
    Assimp::BaseImporter* imp = importer.GetImporter(i);
    if (imp != nullptr && imp != keep) others.push_back(imp);
  }
  for (Assimp::BaseImporter* imp : others) {
    importer.UnregisterLoader(imp);
    delete imp;  // unregistered importers are no longer owned by the Importer
  }
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_PreTransformVertices;
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), flags, format.c_str());
  if (scene == nullptr) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "unreadable";
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw InputError(source + ": cannot parse " + format + " mesh: " + why);
  }
  object::TriangleMesh mesh;
  std::size_t total_vertices = 0, total_faces = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    total_vertices += scene->mMeshes[m]->mNumVertices;
    total_faces += scene->mMeshes[m]->mNumFaces;
  }
  if (total_vertices > limits.max_vertices || total_faces > limits.max_faces) {
    throw InputError(source + ": mesh has " + std::to_string(total_vertices) + " vertices and " +
                     std::to_string(total_faces) + " faces (limits " + std::to_string(limits.max_vertices) + ", " +
                     std::to_string(limits.max_faces) + ")");
  }
  mesh.vertices.reserve(total_vertices);
  mesh.faces.reserve(total_faces);
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    if (am == nullptr || am->mVertices == nullptr) continue;
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3 || face.mIndices == nullptr) continue;  // lines/points after SortByPType
      std::array<std::uint32_t, 3> tri{};
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= am->mNumVertices) ok = false;
        tri[k] = base + face.mIndices[k];
      }
      if (!ok) throw InputError(source + ": face " + std::to_string(f) + " has an out-of-range vertex index");
      mesh.faces.push_back(tri);
    }
  }
  return mesh;
}

}  // namespace

object::TriangleMesh parseMesh(const std::string& bytes, const std::string& format, const std::string& source,
                               const LoadLimits& limits) {
  if (!supportedMeshFormat(format)) {
    throw InputError(source + ": unsupported mesh format '" + format + "' (supported: obj, stl, ply, off)");
  }
  if (bytes.empty()) throw InputError(source + ": empty file");
  if (bytes.size() > limits.max_file_bytes) throw InputError(source + ": file too large");
  object::TriangleMesh mesh;
  if (format == "ply") {
    detail::PlyContent ply = detail::parsePly(bytes, source, limits);
    if (ply.declared_faces == 0) throw InputError(source + ": PLY has no faces (a point cloud, not a mesh)");
    mesh.vertices = std::move(ply.vertices);
    mesh.faces = std::move(ply.faces);
  } else if (format == "off") {
    requireText(bytes, source, format);
    mesh = detail::parseOff(bytes, source, limits);
  } else if (format == "obj") {
    requireText(bytes, source, format);
    mesh = detail::parseObj(bytes, source, limits);
  } else {
    mesh = parseStl(bytes, source, limits);
  }
  object::validateMesh(mesh, source);
  return mesh;
}

}  // namespace graspmap::io
