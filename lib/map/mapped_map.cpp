#include "graspmap/map/mapped_map.hpp"

#include <stdexcept>

#include "map_checks.hpp"
#include "map_decode.hpp"

namespace graspmap::map {

struct MappedMap::Impl {
  explicit Impl(const std::string& path) : file(path) {}
  detail::MappedFile file;
  GraspMap map;
  detail::PoseLayout layout;
};

MappedMap::MappedMap(const std::string& path) : impl_(std::make_unique<Impl>(path)) {
  Impl& d = *impl_;
  d.layout = detail::decodeAllButPoses(d.file.data(), d.file.size(), path, d.map);
  // GraspMap::validate's steps, the poses in voxel order as it visits them.
  const GraspMap& m = d.map;
  detail::validateBeforePoses(m, path, d.layout.count);
  PoseRecord r;
  for (std::size_t v = 0; v < m.dims.size(); ++v)
    for (std::uint32_t k = 0; k < m.voxel_count[v]; ++k) {
      const std::size_t i = m.voxel_first[v] + k;
      d.layout.read(i, r, true);
      detail::validatePose(m, path, v, i, r);
    }
  detail::validateAfterPoses(m, path);
}

MappedMap::~MappedMap() = default;

const GraspMap& MappedMap::map() const {
  return impl_->map;
}

std::size_t MappedMap::poseCount() const {
  return impl_->layout.count;
}

void MappedMap::readPose(std::size_t i, PoseRecord& r, bool regions) const {
  if (i >= impl_->layout.count)
    throw std::out_of_range("MappedMap::readPose: pose " + std::to_string(i) + " of " +
                            std::to_string(impl_->layout.count));
  impl_->layout.read(i, r, regions);
}

PoseRecord MappedMap::pose(std::size_t i, bool regions) const {
  PoseRecord r;
  readPose(i, r, regions);
  return r;
}

}  // namespace graspmap::map
