#pragma once
/// The map reader's steps (private to lib/map), shared by loadMap and parseMap (map_file.cpp),
/// which decode every pose into a GraspMap, and MappedMap (mapped_map.cpp), which reads a pose from
/// the file when asked. Both run the same checks in the same order (map_checks.hpp): a file is
/// refused by both with the same message.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "graspmap/map/grasp_map.hpp"

namespace graspmap::map::detail {

/// Where the pose records and their region points lie in the file (checked against the counts).
struct PoseLayout {
  const char* records = nullptr;  ///< POSES: `count` records of `record` bytes
  std::size_t count = 0, record = 0;
  std::uint32_t fingers = 0, dofs = 0;
  /// REGIONS' region points (u32), pose after pose; null in a map without region points.
  const char* regions = nullptr;
  /// Per pose + 1: the first of its region points (empty in a map without region points).
  std::vector<std::uint64_t> region_first;
  /// Pose i's record into r (its vectors reused), with its region points when `with_regions`
  /// (else r.region is empty). Values as stored; GraspMap::validate's pose checks are not run.
  void read(std::size_t i, PoseRecord& r, bool with_regions) const;
};

/// The frame (header, table, every section's checksum, the padding), then every section but the
/// pose records and their region points into m (m.poses stays empty), the sections' sizes and
/// counts checked against each other; returns where the poses lie.
PoseLayout decodeAllButPoses(const char* data, std::size_t size, const std::string& src, GraspMap& m);

/// A regular file mapped read-only (mmap) for the object's life; refused with InputError (the
/// path and the reason) when it cannot be opened, is not a regular file or is empty.
class MappedFile {
 public:
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  [[nodiscard]] const char* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace graspmap::map::detail
