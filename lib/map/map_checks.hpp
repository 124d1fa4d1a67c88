#pragma once
/// GraspMap::validate in its three steps (private to lib/map), so that a reader that does not keep
/// the pose records (MappedMap) runs the same checks in the same order as one that does: the same
/// map is refused by both with the same message (docs/map-format.md, "Content checks").

#include <cstddef>
#include <string>

#include "graspmap/map/grasp_map.hpp"

namespace graspmap::map::detail {

/// Grid, hand, the per-voxel arrays, the poses' contiguity (their count is `pose_count`), the object.
void validateBeforePoses(const GraspMap& m, const std::string& src, std::size_t pose_count);
/// Pose `i` of voxel `v` and its region points.
void validatePose(const GraspMap& m, const std::string& src, std::size_t v, std::size_t i, const PoseRecord& p);
/// The zones, the nearest table and the provenance keys.
void validateAfterPoses(const GraspMap& m, const std::string& src);

}  // namespace graspmap::map::detail
