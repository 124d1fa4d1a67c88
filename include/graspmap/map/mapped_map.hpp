#pragma once
/// A map file mapped read-only and checked whole, whose pose records are read from the file when
/// asked instead of being decoded into memory at once: for the light commands (info, lookup) that
/// read a few poses, or one pass over them, of a large map (docs/map-format.md, "Reading a map").
/// It refuses exactly the files loadMap refuses, with the same message.

#include <cstddef>
#include <memory>
#include <string>

#include "graspmap/map/grasp_map.hpp"

namespace graspmap::map {

class MappedMap {
 public:
  /// Maps the file and runs every check of loadMap in its order: the frame and every section's
  /// checksum, the sections' counts, and the content checks of GraspMap::validate, each pose read
  /// once (into one reused record) and dropped. Throws InputError as loadMap does, naming the path.
  explicit MappedMap(const std::string& path);
  ~MappedMap();
  MappedMap(const MappedMap&) = delete;
  MappedMap& operator=(const MappedMap&) = delete;

  /// Everything but the pose records: grid, voxels (voxel_first, voxel_count), the nearest table,
  /// zones, object (with its region surface), hand and provenance. Its `poses` is empty: the pose
  /// count is poseCount(), a record readPose().
  [[nodiscard]] const GraspMap& map() const;
  [[nodiscard]] std::size_t poseCount() const;
  /// Pose i's record (checked at construction), with its region points when `regions` (else
  /// r.region is empty); r's vectors are reused. Throws std::out_of_range for i >= poseCount().
  void readPose(std::size_t i, PoseRecord& r, bool regions = true) const;
  [[nodiscard]] PoseRecord pose(std::size_t i, bool regions = true) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspmap::map
