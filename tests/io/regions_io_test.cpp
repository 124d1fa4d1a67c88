#include "graspmap/io/regions_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

using namespace graspmap;

namespace {

object::SurfaceSamples fourSamples() {
  object::SurfaceSamples s;
  for (int i = 0; i < 4; ++i) {
    s.points.emplace_back(0.01 * i, 0.5, -0.25);
    s.normals.emplace_back(0, 0, 1);
    s.areas.push_back(1e-5);
  }
  return s;
}

}  // namespace

TEST(RegionsIo, CsvHasOneRowPerRegionSampleNamedByItsFinger) {
  const std::string csv = io::regionsCsv(fourSamples(), {{0, 2}, {3}}, {"thumb", "index"});
  EXPECT_EQ(csv, "finger,x,y,z,nx,ny,nz\n"
                 "thumb,0,0.5,-0.25,0,0,1\n"
                 "thumb,0.02,0.5,-0.25,0,0,1\n"
                 "index,0.03,0.5,-0.25,0,0,1\n");
  // Regions without a name are numbered.
  EXPECT_NE(io::regionsCsv(fourSamples(), {{1}}, {}).find("\n0,0.01,"), std::string::npos);
}

TEST(RegionsIo, PlyHoldsEverySampleWithTheLowestFingerWhoseRegionHoldsIt) {
  const std::string ply = io::regionsPly(fourSamples(), {{0, 1}, {1, 2}});
  const std::string end = "end_header\n";
  const std::size_t body = ply.find(end) + end.size();
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("element vertex 4\n"), std::string::npos);
  EXPECT_NE(ply.find("property int scalar_region\n"), std::string::npos);
  constexpr std::size_t kVertex = 6 * 4 + 3 + 4;
  ASSERT_EQ(ply.size() - body, 4 * kVertex);
  const int expected[4] = {0, 0, 1, -1};  // sample 1 is in both: the lower finger wins
  for (std::size_t i = 0; i < 4; ++i) {
    std::int32_t region = 0;
    std::memcpy(&region, ply.data() + body + i * kVertex + 27, 4);
    EXPECT_EQ(region, expected[i]) << "sample " << i;
    float x = 0;
    std::memcpy(&x, ply.data() + body + i * kVertex, 4);
    EXPECT_FLOAT_EQ(x, static_cast<float>(0.01 * static_cast<double>(i)));
  }
  // Samples of no region are grey; the regions' colours differ from it and from each other.
  auto rgb = [&](std::size_t i) { return ply.substr(body + i * kVertex + 24, 3); };
  EXPECT_EQ(rgb(3), std::string("\xaa\xaa\xaa", 3));
  EXPECT_NE(rgb(0), rgb(3));
  EXPECT_NE(rgb(0), rgb(2));
}
