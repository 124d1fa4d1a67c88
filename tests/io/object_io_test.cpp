#include "graspmap/io/object_io.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/object/mass_properties.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using graspmap::test::TempDir;

namespace {
std::string randomBytes(std::size_t n, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(rng.next() & 0xFF);
  return s;
}
}  // namespace

TEST(ObjectIo, WriteAndReadBackEveryMeshFormat) {
  TempDir dir;
  const object::TriangleMesh cyl = object::makeCylinder(0.04, 0.12, 48);
  const double v = object::massProperties(cyl).signed_volume;
  for (const std::string ext : {"obj", "ply", "stl"}) {
    const std::string path = dir.file("cyl." + ext);
    io::writeMesh(cyl, path);
    const object::ObjectModel m = io::loadObject(path, {});
    EXPECT_TRUE(m.watertight) << ext;
    EXPECT_NEAR(*m.volume, v, 1e-7 * v) << ext;  // stl stores floats
    EXPECT_EIGEN_NEAR(m.center_of_mass, Eigen::Vector3d::Zero(), 1e-7) << ext;
  }
}

TEST(ObjectIo, AnOffTetrahedronHasVolumeOneSixth) {
  TempDir dir;
  const std::string path = dir.write("tet.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  object::ObjectOptions opt;
  opt.sampling.spacing = 0.05;
  const object::ObjectModel m = io::loadObject(path, opt);
  EXPECT_TRUE(m.watertight);
  EXPECT_NEAR(*m.volume, 1.0 / 6.0, 1e-12);
  EXPECT_EIGEN_NEAR(m.center_of_mass, Eigen::Vector3d(0.25, 0.25, 0.25), 1e-12);
}

TEST(ObjectIo, BundledMugIsWatertight) {
  const object::ObjectModel m = io::loadObject(test::sourceDir() + "/meshes/025_mug.ply", {});
  EXPECT_TRUE(m.watertight);
  EXPECT_EQ(m.topology->faces, 16384u);
  EXPECT_NEAR(*m.volume, 1.3812e-4, 1e-7);
  EXPECT_GT(m.samples.size(), 2000u);
  // Bounding box from the YCB README: 0.117 x 0.093 x 0.081 m.
  EXPECT_NEAR(m.bbox.sizes().x(), 0.117, 0.001);
  EXPECT_NEAR(m.bbox.sizes().y(), 0.093, 0.001);
  EXPECT_NEAR(m.bbox.sizes().z(), 0.081, 0.001);
}

TEST(ObjectIo, PointCloudsWithAndWithoutNormals) {
  TempDir dir;
  const object::SurfaceSamples s = object::sampleSurface(object::makeBox({0.05, 0.05, 0.05}), {0.004, 1, 24});
  std::string plain = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                      std::to_string(s.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(s.size()) +
                      "\nDATA ascii\n";
  std::string normals = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\n"
                        "COUNT 1 1 1 1 1 1\nWIDTH " + std::to_string(s.size()) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                        std::to_string(s.size()) + "\nDATA ascii\n";
  std::string ply = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(s.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (std::size_t i = 0; i < s.size(); ++i) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%.7g %.7g %.7g", s.points[i].x(), s.points[i].y(), s.points[i].z());
    plain += std::string(buf) + "\n";
    ply += std::string(buf) + "\n";
    char nb[128];
    std::snprintf(nb, sizeof nb, " %.7g %.7g %.7g\n", s.normals[i].x(), s.normals[i].y(), s.normals[i].z());
    normals += std::string(buf) + nb;
  }
  for (const auto& [name, text] : {std::pair{"plain.pcd", plain}, std::pair{"normals.pcd", normals}, std::pair{"cloud.ply", ply}}) {
    const std::string path = dir.write(name, text);
    const object::ObjectModel m = io::loadObject(path, {});
    EXPECT_EQ(m.kind, object::ObjectKind::PointCloud) << name;
    EXPECT_EQ(m.samples.size(), s.size()) << name;
    for (std::size_t i = 0; i < m.samples.size(); ++i) {
      EXPECT_GT(m.samples.normals[i].dot(m.samples.points[i]), 0.0) << name << " " << i;
    }
  }
}

TEST(ObjectIo, BadFilesGiveClearErrors) {
  TempDir dir;
  EXPECT_THROW_MSG((void)io::loadObject(dir.file("missing.obj"), {}), InputError, "missing.obj: No such file");
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("empty.obj", ""), {}), InputError, "empty.obj: empty file");
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("x.xyz", "1 2 3"), {}), InputError, "unsupported object format 'xyz'");
  EXPECT_THROW_MSG((void)io::loadObject(dir.path().string(), {}), InputError, "not a regular file");
  for (const std::string ext : {"obj", "off", "stl", "ply", "pcd"}) {
    const std::string path = dir.write("random." + ext, randomBytes(4096, 17));
    EXPECT_THROW((void)io::loadObject(path, {}), InputError) << ext;
  }
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"), {}), InputError,
                   "non-finite");
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), {}), InputError,
                   "every face has zero area");
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("points.obj", "v 0 0 0\nv 1 0 0\n"), {}), InputError, "points.obj");
  // An empty PCD (POINTS 0) is refused before PCL converts it.
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("none.pcd", "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                                        "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n"),
                                   {}),
                   InputError, "none.pcd");
  // Truncated binary STL.
  TempDir d2;
  io::writeMesh(object::makeBox({1, 1, 1}), d2.file("box.stl"));
  std::string stl = readFile(d2.file("box.stl"));
  stl.resize(stl.size() - 20);
  EXPECT_THROW_MSG((void)io::loadObject(dir.write("trunc.stl", stl), {}), InputError, "corrupt or truncated");
  // Caps on size.
  io::LoadLimits tiny;
  tiny.max_file_bytes = 10;
  EXPECT_THROW_MSG((void)io::loadObject(d2.file("box.stl"), {}, tiny), InputError, "above the limit");
}

/// PCL's readHeader allocates POINTS x point_step bytes at the POINTS line, with point_step summed
/// in a wrapping int: before the check, the first three headers made it throw std::bad_alloc on a
/// 23 GB machine (under AddressSanitizer: an out-of-memory abort; found by Fuzz.PcdCloud) and the
/// fourth made it allocate 12 MB for a 500-byte file. Each is refused by name before PCL runs.
TEST(ObjectIo, PcdHeaderCannotMakePclAllocateWhatTheFileDoesNotHold) {
  TempDir dir;
  const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n";
  const std::string tail =
      "WIDTH 24\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 24\nDATA binary\n" + std::string(288, '\0');
  const struct {
    const char* name;
    std::string text;
    const char* message;
  } cases[] = {
      {"count_minus_3.pcd", head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 -3\n" + tail,
       "PCD header line 6: COUNT value '-3' is not a whole number in [0, 65536]"},
      {"size_minus_1e308.pcd", head + "SIZE -1e308 4 4\nTYPE F F F\nCOUNT 1 1 1\n" + tail,
       "PCD header line 4: SIZE value '-1e308' is not a whole number in [0, 8]"},
      {"points_4294967295.pcd",
       head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4294967295\nHEIGHT 1\nPOINTS 4294967295\nDATA binary\n",
       "point cloud has 4294967295 points (limit exceeded)"},
      {"points_beyond_data.pcd", head + "SIZE 8 8 8\nTYPE F F F\nCOUNT 65536 1 1\n" + tail,
       "PCD header declares 24 points of 524304 bytes (12583296 bytes) but only 288 bytes of data follow"},
  };
  for (const auto& c : cases) {
    EXPECT_THROW_MSG((void)io::readCloud(dir.write(c.name, c.text)), InputError, c.message);
  }
  // The same header with a sane COUNT is read (the check refuses no valid file).
  std::string ok = head + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n" + tail;
  for (std::size_t i = 0; i < 24; ++i) {
    const float p[3] = {0.03f * static_cast<float>(i % 2), 0.03f * static_cast<float>((i / 2) % 3),
                        0.01f * static_cast<float>(i)};
    std::memcpy(&ok[ok.size() - 288 + 12 * i], p, sizeof p);
  }
  EXPECT_EQ(io::readCloud(dir.write("ok.pcd", ok)).points.size(), 24u);
}

TEST(Files, AtomicWriteLeavesNothingOnFailure) {
  TempDir dir;
  EXPECT_THROW_MSG(writeFileAtomic(dir.file("no/such/dir/out.bin"), "x"), InputError, "cannot create");
  writeFileAtomic(dir.file("out.bin"), "hello");
  EXPECT_EQ(readFile(dir.file("out.bin")), "hello");
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) n += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(n, 1u);  // no temporary left behind
}
