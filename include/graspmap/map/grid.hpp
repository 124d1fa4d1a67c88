#pragma once
/// The voxel grid of a graspability map: voxel (i, j, k) has centre origin + sigma (i, j, k) + sigma/2
/// and linear index i + nx (j + ny k).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

namespace graspmap::map {

struct GridDims {
  std::int32_t nx = 0, ny = 0, nz = 0;
  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny) * static_cast<std::size_t>(nz);
  }
  [[nodiscard]] std::size_t index(std::int32_t i, std::int32_t j, std::int32_t k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
  }
  /// nx ny nz does not fit in 64 bits (a crafted grid whose product would wrap).
  [[nodiscard]] bool overflows() const {
    const std::uint64_t xy = static_cast<std::uint64_t>(nx) * static_cast<std::uint64_t>(ny);  // < 2^62
    return nz > 0 && xy > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(nz);
  }
  [[nodiscard]] std::array<std::int32_t, 3> ijk(std::size_t idx) const {
    const auto x = static_cast<std::size_t>(nx), y = static_cast<std::size_t>(ny);
    return {static_cast<std::int32_t>(idx % x), static_cast<std::int32_t>((idx / x) % y), static_cast<std::int32_t>(idx / (x * y))};
  }
};

}  // namespace graspmap::map
