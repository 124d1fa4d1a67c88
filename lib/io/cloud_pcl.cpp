// PCL I/O is included here only, and reads PCD only: PLY clouds go through graspmap's own bounded
// PLY reader (mesh_formats.cpp), which also knows the nx/ny/nz normal names.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cstring>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/io/object_io.hpp"
#include "mesh_formats.hpp"

namespace graspmap::io {

namespace {

/// What PCL 1.13's PCDReader::read does not check before it reads the body (each one a segfault
/// or a hang found by tests/fuzz): at least one field; every field of a known type with a count
/// in [1, 65536]; offsets and point_step as the sum of the sizes (a negative SIZE or COUNT wraps
/// them); a point count within the limit and within the bytes after DATA (binary: the exact
/// size; compressed: the two size words and a raw size of points x point_step; ASCII: one line
/// per point at least).
void checkPcdHeader(const pcl::PCLPointCloud2& h, int data_type, std::size_t data_idx, const std::string& bytes,
                    const std::string& path, const LoadLimits& limits) {
  if (h.fields.empty()) throw InputError(path + ": PCD header declares no fields");
  if (h.fields.size() > 256)
    throw InputError(path + ": PCD header declares " + std::to_string(h.fields.size()) + " fields (at most 256)");
  std::uint64_t step = 0;
  for (const auto& f : h.fields) {
    const int size = pcl::getFieldSize(f.datatype);
    if (size <= 0) throw InputError(path + ": PCD field '" + f.name + "' has an unknown SIZE/TYPE");
    if (f.count < 1 || f.count > 65536) {
      throw InputError(path + ": PCD field '" + f.name + "' has COUNT " +
                       std::to_string(static_cast<std::int32_t>(f.count)) + " (must be in [1, 65536])");
    }
    if (f.offset != step) throw InputError(path + ": PCD field '" + f.name + "' has an inconsistent SIZE or COUNT");
    step += static_cast<std::uint64_t>(size) * f.count;
  }
  if (step != h.point_step) throw InputError(path + ": PCD header's SIZE and COUNT do not add up");
  const std::uint64_t n = static_cast<std::uint64_t>(h.width) * h.height;
  if (n > limits.max_vertices)
    throw InputError(path + ": point cloud has " + std::to_string(n) + " points (limit exceeded)");
  if (n == 0) throw InputError(path + ": empty point cloud (0 points)");
  if (data_idx > bytes.size()) throw InputError(path + ": PCD truncated: no data after DATA");
  const std::uint64_t left = bytes.size() - data_idx;
  if (data_type == 1 && n * step > left) {
    throw InputError(path + ": PCD declares " + std::to_string(n) + " points of " + std::to_string(step) +
                     " bytes but only " + std::to_string(left) + " bytes of data follow (truncated or corrupt)");
  }
  if (data_type == 2) {
    std::uint32_t sizes[2] = {0, 0};
    if (left < sizeof sizes) throw InputError(path + ": PCD truncated: no compressed data sizes after DATA");
    std::memcpy(sizes, bytes.data() + data_idx, sizeof sizes);
    if (sizes[0] > left - sizeof sizes || sizes[1] != n * step) {
      throw InputError(path + ": PCD compressed sizes " + std::to_string(sizes[0]) + " / " + std::to_string(sizes[1]) +
                       " do not match the file or its " + std::to_string(n) + " points (corrupt or truncated)");
    }
  }
  if (data_type == 0) {
    const auto lines = static_cast<std::uint64_t>(
                           std::count(bytes.begin() + static_cast<std::ptrdiff_t>(data_idx), bytes.end(), '\n')) +
                       1;
    if (n > lines) {
      throw InputError(path + ": PCD declares " + std::to_string(n) + " points but only " + std::to_string(lines) +
                       " lines of data follow (truncated or corrupt)");
    }
  }
}

}  // namespace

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
    // The header first: PCL's read() trusts it (checkPcdHeader).
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int pcd_version = 0, data_type = 0;
    unsigned int data_idx = 0;
    rc = reader.readHeader(path, blob, origin, orientation, pcd_version, data_type, data_idx);
    if (rc >= 0) {
      checkPcdHeader(blob, data_type, data_idx, bytes, path, limits);
      blob = pcl::PCLPointCloud2();
      rc = reader.read(path, blob);
    }
  } catch (const InputError&) {
    throw;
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
