#pragma once
/// Writing contact regions: CSV (one line per sample of every region) and a PLY of all samples
/// coloured by region, for MeshLab and CloudCompare (docs/grasp-analysis.md).

#include <cstdint>
#include <string>
#include <vector>

#include "graspmap/object/sampling.hpp"

namespace graspmap::io {

/// Header `finger,x,y,z,nx,ny,nz`, then one line per sample of each region (finger names).
[[nodiscard]] std::string regionsCsv(const object::SurfaceSamples& samples,
                                     const std::vector<std::vector<std::uint32_t>>& regions,
                                     const std::vector<std::string>& finger_names);

/// Binary little-endian PLY: x y z nx ny nz (float), red green blue (uchar), scalar_region (int,
/// lowest finger index whose region holds the sample, -1 for none).
[[nodiscard]] std::string regionsPly(const object::SurfaceSamples& samples,
                                     const std::vector<std::vector<std::uint32_t>>& regions);

/// The same, each written atomically to `path`.
void writeRegionsCsv(const object::SurfaceSamples& samples, const std::vector<std::vector<std::uint32_t>>& regions,
                     const std::vector<std::string>& finger_names, const std::string& path);
void writeRegionsPly(const object::SurfaceSamples& samples, const std::vector<std::vector<std::uint32_t>>& regions,
                     const std::string& path);

}  // namespace graspmap::io
