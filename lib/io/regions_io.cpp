#include "graspmap/io/regions_io.hpp"

#include <array>
#include <cstdio>
#include <cstring>

#include "graspmap/core/files.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::io {

std::string regionsCsv(const object::SurfaceSamples& samples, const std::vector<std::vector<std::uint32_t>>& regions,
                       const std::vector<std::string>& names) {
  std::string out = "finger,x,y,z,nx,ny,nz\n";
  char buf[256];
  for (std::size_t f = 0; f < regions.size(); ++f) {
    for (auto s : regions[f]) {
      const auto& p = samples.points[s];
      const auto& n = samples.normals[s];
      std::snprintf(buf, sizeof buf, ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", p.x(), p.y(), p.z(), n.x(), n.y(), n.z());
      out += (f < names.size() ? csvField(names[f]) : std::to_string(f)) + buf;
    }
  }
  return out;
}

std::string regionsPly(const object::SurfaceSamples& samples, const std::vector<std::vector<std::uint32_t>>& regions) {
  static const std::array<std::array<unsigned char, 3>, 6> palette{
      {{230, 57, 70}, {29, 120, 200}, {46, 160, 67}, {240, 160, 20}, {140, 80, 200}, {20, 180, 180}}};
  std::vector<int> region(samples.size(), -1);
  for (std::size_t f = regions.size(); f-- > 0;)
    for (auto s : regions[f]) region[s] = static_cast<int>(f);
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment graspmap contact regions\nelement vertex " +
                    std::to_string(samples.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                    "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
                    "property int scalar_region\nend_header\n";
  for (std::size_t i = 0; i < samples.size(); ++i) {
    float v[6];
    for (int k = 0; k < 3; ++k) {
      v[k] = static_cast<float>(samples.points[i][k]);
      v[3 + k] = static_cast<float>(samples.normals[i][k]);
    }
    out.append(reinterpret_cast<const char*>(v), sizeof v);
    const std::array<unsigned char, 3> grey{170, 170, 170};
    const auto& c = region[i] < 0 ? grey : palette[static_cast<std::size_t>(region[i]) % palette.size()];
    out.append(reinterpret_cast<const char*>(c.data()), 3);
    const std::int32_t r = region[i];
    out.append(reinterpret_cast<const char*>(&r), 4);
  }
  return out;
}

void writeRegionsCsv(const object::SurfaceSamples& samples, const std::vector<std::vector<std::uint32_t>>& regions,
                     const std::vector<std::string>& finger_names, const std::string& path) {
  writeFileAtomic(path, regionsCsv(samples, regions, finger_names));
}

void writeRegionsPly(const object::SurfaceSamples& samples, const std::vector<std::vector<std::uint32_t>>& regions,
                     const std::string& path) {
  writeFileAtomic(path, regionsPly(samples, regions));
}

}  // namespace graspmap::io
