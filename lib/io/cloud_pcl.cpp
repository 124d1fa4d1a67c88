// PCL I/O is included here only, and reads PCD only: PLY clouds go through graspmap's own bounded
// PLY reader (mesh_formats.cpp), which also knows the nx/ny/nz normal names.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/io/object_io.hpp"
#include "mesh_formats.hpp"

namespace graspmap::io {

object::PointCloud readCloud(const std::string& path, const LoadLimits& limits) {
  const std::string ext = extension(path);
  if (ext != "pcd" && ext != "ply") {
    throw InputError(path + ": unsupported point cloud format '" + ext + "' (supported: pcd, ply)");
  }
  const std::string bytes = readFile(path, limits.max_file_bytes);  // existence, size cap
  if (bytes.empty()) throw InputError(path + ": empty file");
  if (ext == "ply") {
    detail::PlyContent ply = detail::parsePly(bytes, path, limits);
    if (ply.declared_faces > 0) throw InputError(path + ": PLY has faces (a mesh, not a point cloud)");
    if (ply.vertices.empty()) throw InputError(path + ": empty point cloud (0 points)");
    object::PointCloud cloud;
    cloud.points = std::move(ply.vertices);
    cloud.normals = std::move(ply.normals);
    object::validateCloud(cloud, path);
    return cloud;
  }
  if (ext == "pcd") {
    // A PCD file starts with comments or a VERSION/FIELDS line.
    const auto first = bytes.find_first_not_of(" \t\r\n");
    if (first == std::string::npos ||
        (bytes[first] != '#' && bytes.compare(first, 7, "VERSION") != 0 && bytes.compare(first, 6, "FIELDS") != 0)) {
      throw InputError(path + ": not a PCD file (no PCD header)");
    }
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // errors come back to us, not to stderr
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  try {
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot parse " + ext + " point cloud: " + e.what());
  }
  if (rc < 0) throw InputError(path + ": cannot parse " + ext + " point cloud (malformed header or data)");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n > limits.max_vertices)
    throw InputError(path + ": point cloud has " + std::to_string(n) + " points (limit exceeded)");
  // Before any conversion: PCL's fromPCLPointCloud2 indexes the data of an empty cloud.
  if (n == 0 || blob.data.empty()) throw InputError(path + ": empty point cloud (0 points)");
  bool has_xyz = false, has_normals = false;
  for (const auto& f : blob.fields) {
    if (f.name == "x") has_xyz = true;
    if (f.name == "normal_x") has_normals = true;
  }
  if (!has_xyz) throw InputError(path + ": point cloud has no x/y/z fields");
  object::PointCloud cloud;
  if (has_normals) {
    pcl::PointCloud<pcl::PointNormal> pc;
    pcl::fromPCLPointCloud2(blob, pc);
    for (const auto& p : pc) {
      cloud.points.emplace_back(p.x, p.y, p.z);
      cloud.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> pc;
    pcl::fromPCLPointCloud2(blob, pc);
    for (const auto& p : pc) cloud.points.emplace_back(p.x, p.y, p.z);
  }
  object::validateCloud(cloud, path);
  return cloud;
}

}  // namespace graspmap::io
