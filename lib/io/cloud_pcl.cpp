// PCL I/O is included here only, and reads PCD only: PLY clouds go through graspmap's own bounded
// PLY reader (mesh_formats.cpp), which also knows the nx/ny/nz normal names.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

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

/// The whitespace-separated words of a PCD header line, as PCL splits it (space, tab, CR).
std::vector<std::string> pcdWords(const std::string& line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    const std::size_t b = line.find_first_not_of(" \t\r", i);
    if (b == std::string::npos) break;
    const std::size_t e = std::min(line.find_first_of(" \t\r", b), line.size());
    out.push_back(line.substr(b, e - b));
    i = e;
  }
  return out;
}

/// A header number: decimal digits only (PCL's `>> int` would take "-1" from "-1e308", "4" from
/// "4.5" and wrap what does not fit), at most `max`.
std::uint64_t pcdNumber(const std::string& word, std::uint64_t max, const std::string& where) {
  std::uint64_t v = 0;
  bool ok = !word.empty() && word.size() <= 19;
  for (const char c : word) ok = ok && c >= '0' && c <= '9';
  if (ok) v = std::stoull(word);
  if (!ok || v > max)
    throw InputError(where + "'" + word + "' is not a whole number in [0, " + std::to_string(max) + "]");
  return v;
}

/// PCL 1.13's readHeader allocates POINTS x point_step bytes at the POINTS line, point_step being
/// what it has summed so far (4 per FIELDS name, then the SIZEs, then SIZE x COUNT) in an int that
/// wraps: `SIZE -1e308 ...`, `COUNT -1` or `POINTS 4294967295` in a file of a few hundred bytes
/// asked for 51-103 GB before checkPcdHeader could look at the header (found under ASan by
/// Fuzz.PcdCloud; without the fuzzer's 2 GiB cap, memory the file does not justify). This walks
/// the header lines the way readHeader does (an empty line skipped, the prefix of the first word
/// names the line, the walk ends at the first line no keyword names) and refuses, before PCL runs,
/// SIZE, COUNT and POINTS values that are not plain numbers in range, and a POINTS x point_step that
/// the bytes after DATA cannot hold: binary, exactly; compressed, at LZF's most (88 output bytes
/// per 3 input bytes); ASCII, 8 bytes per value of at least 2 characters.
void checkPcdAllocation(const std::string& bytes, const std::string& path, const LoadLimits& limits) {
  std::vector<std::uint64_t> sizes;
  std::uint64_t step = 0, most = 0, most_points = 0;
  std::size_t data_idx = bytes.size(), pos = 0, line_no = 0;
  int data_type = 0;
  while (pos < bytes.size()) {
    const std::size_t end = std::min(bytes.find('\n', pos), bytes.size());
    const std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> w = pcdWords(line);
    if (w.empty()) break;
    const auto is = [&](const char* key) { return w[0].rfind(key, 0) == 0; };
    const std::string where = path + ": PCD header line " + std::to_string(line_no) + ": " + w[0] + " value ";
    if (is("#") || is("VERSION") || is("TYPE") || is("WIDTH") || is("HEIGHT") || is("VIEWPOINT")) continue;
    if (is("FIELDS") || is("COLUMNS")) {
      if (w.size() > 257)
        throw InputError(path + ": PCD header declares " + std::to_string(w.size() - 1) + " fields (at most 256)");
      sizes.assign(w.size() - 1, 4);
      step = 4 * sizes.size();
    } else if (is("SIZE")) {
      sizes.clear();
      step = 0;
      for (std::size_t i = 1; i < w.size() && i <= 256; ++i) sizes.push_back(pcdNumber(w[i], 8, where));
      for (const std::uint64_t s : sizes) step += s;
    } else if (is("COUNT")) {
      step = 0;
      for (std::size_t i = 1; i < w.size() && i <= 256; ++i) {
        const std::uint64_t c = pcdNumber(w[i], 65536, where);
        step += c * (i - 1 < sizes.size() ? sizes[i - 1] : 8);
      }
    } else if (is("POINTS")) {
      const std::uint64_t n = w.size() < 2 ? 0 : pcdNumber(w[1], std::uint64_t{0xFFFFFFFF}, where);
      if (n > limits.max_vertices)
        throw InputError(path + ": point cloud has " + std::to_string(n) + " points (limit exceeded)");
      if (n * step > most) most_points = n;
      most = std::max(most, n * step);
    } else if (is("DATA")) {
      data_idx = std::min(pos, bytes.size());
      data_type = w.size() < 2 ? 0 : w[1].rfind("binary_compressed", 0) == 0 ? 2 : w[1].rfind("binary", 0) == 0 ? 1 : 0;
    } else {
      break;
    }
  }
  const std::uint64_t left = bytes.size() - data_idx;
  const std::uint64_t room = data_type == 1 ? left : data_type == 2 ? 88 * left : 4 * (left + 1);
  if (most > room) {
    throw InputError(path + ": PCD header declares " + std::to_string(most_points) + " points of " +
                     std::to_string(most / std::max<std::uint64_t>(most_points, 1)) + " bytes (" +
                     std::to_string(most) + " bytes) but only " + std::to_string(left) +
                     " bytes of data follow (truncated or corrupt)");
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
    // The numbers that size PCL's first allocation, then the header as PCL read it: read()
    // trusts it (checkPcdHeader).
    checkPcdAllocation(bytes, path, limits);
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
