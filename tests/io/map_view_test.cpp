// The viewer's data (data.js) and trajectory reader, checked against the map's own fields: the
// test decodes the base64 block with its own decoder and reads the arrays at the offsets the
// header names. The page itself is tested in a real browser (tests/python/test_viewer.py).
#include "graspmap/io/map_view.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <regex>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/io/replay_io.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

namespace {

using graspmap::InputError;
using graspmap::io::ViewInput;

/// Independent of the writer: the RFC 4648 alphabet decoded by lookup.
std::string decodeBase64(const std::string& s) {
  std::string out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char ch : s) {
    if (ch == '=') break;
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* at = std::strchr(alphabet, ch);
    if (at == nullptr || ch == '\0') throw std::runtime_error("not base64");
    acc = (acc << 6) | static_cast<std::uint32_t>(at - alphabet);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

struct Decoded {
  std::string header, blob;
  /// The array `name`: its offset, component count and item count from the header.
  template <class T>
  std::vector<T> array(const std::string& name) const {
    const std::regex re("\"name\":\"" + name +
                        "\",\"type\":\"[a-z0-9]+\",\"components\":([0-9]+),\"count\":([0-9]+),\"offset\":([0-9]+)");
    std::smatch m;
    if (!std::regex_search(header, m, re)) throw std::runtime_error("no array " + name);
    const std::size_t n = std::stoul(m[1]) * std::stoul(m[2]), offset = std::stoul(m[3]);
    EXPECT_EQ(offset % 4, 0u) << name;
    EXPECT_LE(offset + n * sizeof(T), blob.size()) << name;
    std::vector<T> v(n);
    std::memcpy(v.data(), blob.data() + offset, n * sizeof(T));
    return v;
  }
};

Decoded decode(const std::string& js) {
  const std::string head = "window.GRASPMAP_VIEW = {\"header\": ";
  const std::size_t h = js.find(head), d = js.find(",\n\"data\": \"");
  if (h == std::string::npos || d == std::string::npos) throw std::runtime_error("not a data.js");
  Decoded out;
  out.header = js.substr(h + head.size(), d - h - head.size());
  const std::size_t start = d + 11, end = js.find('"', start);
  out.blob = decodeBase64(js.substr(start, end - start));
  return out;
}

TEST(MapView, DataArraysHoldTheMapsOwnNumbersBitForBit) {
  const graspmap::map::GraspMap m = graspmap::test::makeTestMap(11);
  ViewInput in;
  in.map = &m;
  in.map_name = "test.gmap";
  const Decoded d = decode(graspmap::io::viewData(in));
  EXPECT_NE(d.header.find("\"format\":\"graspmap-view 1\""), std::string::npos);
  EXPECT_NE(d.header.find("\"valid_voxels\":" + std::to_string(m.validVoxels()) + ","), std::string::npos);
  EXPECT_NE(d.header.find("\"poses\":" + std::to_string(m.poses.size()) + ","), std::string::npos);
  EXPECT_NE(d.header.find("\"bytes\":" + std::to_string(d.blob.size()) + "}"), std::string::npos);

  const auto ijk = d.array<std::uint32_t>("voxel_ijk");
  const auto first = d.array<std::uint32_t>("voxel_first");
  const auto count = d.array<std::uint32_t>("voxel_count");
  const auto veps = d.array<float>("voxel_epsilon");
  ASSERT_EQ(first.size(), m.validVoxels());
  std::size_t k = 0;
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    if (m.voxel_count[v] == 0) continue;
    const auto c = m.dims.ijk(v);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(ijk[3 * k + a], static_cast<std::uint32_t>(c[a]));
    EXPECT_EQ(first[k], m.voxel_first[v]);
    EXPECT_EQ(count[k], m.voxel_count[v]);
    float best = 0.0f;
    for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p)
      best = std::max(best, m.poses[p].epsilon);
    EXPECT_EQ(veps[k], best);
    ++k;
  }
  const auto pos = d.array<float>("pose_position");
  const auto quat = d.array<float>("pose_orientation");
  const auto tcp = d.array<float>("pose_tcp");
  const auto eps = d.array<float>("pose_epsilon");
  const auto contacts = d.array<std::uint32_t>("pose_contacts");
  const auto q = d.array<float>("pose_q_goal");
  const std::size_t F = m.fingers.size(), D = m.totalDofs();
  ASSERT_EQ(eps.size(), m.poses.size());
  for (std::size_t i = 0; i < m.poses.size(); ++i) {
    const auto& r = m.poses[i];
    EXPECT_EQ(eps[i], r.epsilon);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(pos[3 * i + a], r.position[a]);
    EXPECT_EQ(quat[4 * i], r.orientation.w());  // w first, as in the map file
    EXPECT_EQ(quat[4 * i + 1], r.orientation.x());
    EXPECT_EQ(quat[4 * i + 3], r.orientation.z());
    const Eigen::Vector3d t = m.poseTcp(i);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(tcp[3 * i + a], static_cast<float>(t[a]));
    for (std::size_t f = 0; f < F; ++f) EXPECT_EQ(contacts[F * i + f], r.contacts[f]);
    for (std::size_t j = 0; j < D; ++j) EXPECT_EQ(q[D * i + j], r.q_goal[j]);
  }
  const auto samples = d.array<float>("sample_points");
  ASSERT_EQ(samples.size(), 3 * m.object.sample_points.size());
  EXPECT_EQ(samples[3], m.object.sample_points[1].x());
  EXPECT_THROW((void)d.array<float>("mesh_vertices"), std::runtime_error);  // no mesh given
}

TEST(MapView, DataIsDeterministicAndCarriesTheMeshAndTrajectories) {
  const graspmap::map::GraspMap m = graspmap::test::makeTestMap(12);
  ViewInput in;
  in.map = &m;
  in.map_name = "m";
  graspmap::io::ViewMesh mesh;
  mesh.vertices = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
  mesh.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  in.mesh = mesh;
  graspmap::io::ViewTrajectory tr;
  tr.name = "a.csv";
  tr.t = {0.0f, 0.5f};
  tr.tcp = {{0.1f, 0.2f, 0.3f}, {0.0f, 0.1f, 0.2f}};
  tr.zone = {0, 4};
  tr.target = {-1, 2};
  in.trajectories = {tr};
  const std::string a = graspmap::io::viewData(in);
  EXPECT_EQ(a, graspmap::io::viewData(in));
  const Decoded d = decode(a);
  EXPECT_EQ(d.array<std::uint32_t>("mesh_faces"), (std::vector<std::uint32_t>{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}));
  EXPECT_EQ(d.array<float>("mesh_vertices")[3], 0.1f);
  EXPECT_EQ(d.array<float>("trajectory0_tcp"), (std::vector<float>{0.1f, 0.2f, 0.3f, 0.0f, 0.1f, 0.2f}));
  EXPECT_EQ(d.array<std::uint8_t>("trajectory0_zone"), (std::vector<std::uint8_t>{0, 4}));
  EXPECT_EQ(d.array<std::int32_t>("trajectory0_target"), (std::vector<std::int32_t>{-1, 2}));
  EXPECT_NE(d.header.find("\"final_target\":2"), std::string::npos);

  in.mesh->faces.push_back({0, 1, 4});  // vertex 4 does not exist
  EXPECT_THROW_MSG((void)graspmap::io::viewData(in), InputError, "face index 4 out of range (4 vertices)");
}

std::vector<graspmap::sim::StepRecord> steps() {
  std::vector<graspmap::sim::StepRecord> trace;
  for (int i = 0; i < 4; ++i) {
    graspmap::sim::StepRecord r{};
    r.t = 0.001 * i;
    r.p = Eigen::Vector3d(0.1 - 0.01 * i, 0.2, -0.03 * i);
    r.q = Eigen::Quaterniond::Identity();
    r.wrist = r.p;
    r.zone = i < 2 ? graspmap::fixture::Zone::Outer : graspmap::fixture::Zone::Autonomous;
    r.v_user = r.v_res = Eigen::Vector3d::Zero();
    r.target = i == 0 ? -1 : 3;
    trace.push_back(r);
  }
  return trace;
}

TEST(MapView, TrajectoryCsvOfReplayIsReadBack) {
  const auto trace = steps();
  const auto tr = graspmap::io::parseTrajectoryCsv(graspmap::io::trajectoryCsv(trace), "/x/trajectory.csv", 10);
  EXPECT_EQ(tr.name, "trajectory.csv");
  ASSERT_EQ(tr.t.size(), trace.size());
  for (std::size_t i = 0; i < trace.size(); ++i) {
    EXPECT_FLOAT_EQ(tr.t[i], static_cast<float>(trace[i].t));
    for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(tr.tcp[i][a], static_cast<float>(trace[i].p[a]));
    EXPECT_EQ(tr.zone[i], static_cast<std::uint8_t>(trace[i].zone));
    EXPECT_EQ(tr.target[i], trace[i].target);
  }
}

TEST(MapView, BadTrajectoryRowsNameTheLineAndColumn) {
  const std::string good = graspmap::io::trajectoryCsv(steps());
  auto row = [&](int n) {  // line n (1 = header)
    std::size_t pos = 0;
    for (int i = 1; i < n; ++i) pos = good.find('\n', pos) + 1;
    return std::make_pair(pos, good.find('\n', pos) - pos);
  };
  auto replaced = [&](int line, const std::string& from, const std::string& to) {
    auto [pos, len] = row(line);
    std::string l = good.substr(pos, len);
    const std::size_t at = l.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    l.replace(at, from.size(), to);
    return good.substr(0, pos) + l + good.substr(pos + len);
  };
  using graspmap::io::parseTrajectoryCsv;
  EXPECT_THROW_MSG((void)parseTrajectoryCsv("", "t.csv", 10), InputError, "t.csv: empty file");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(good.substr(0, good.find('\n') + 1), "t.csv", 10), InputError,
                   "t.csv: no rows after the header");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv("t,x,y,zone,target\n0,1,2,outer,-1\n", "t.csv", 10), InputError,
                   "t.csv: line 1: no column 'z'");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(replaced(3, "0.001,", "0.001x,"), "t.csv", 10), InputError,
                   "t.csv: line 3, column t: '0.001x' is not a number");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(replaced(2, "0.1,", "nan,"), "t.csv", 10), InputError,
                   "t.csv: line 2, column x: nan is not finite");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(replaced(4, "autonomous", "inside"), "t.csv", 10), InputError,
                   "t.csv: line 4, column zone: unknown zone 'inside'");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(replaced(4, "0.002,", "0.0005,"), "t.csv", 10), InputError,
                   "t.csv: line 4, column t: time 0.0005 goes back (previous 0.001)");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(good, "t.csv", 3), InputError,
                   "t.csv: line 3, column target: 3 is not -1 or a pose index of the map (3 poses)");
  EXPECT_THROW_MSG((void)parseTrajectoryCsv(replaced(2, ",outer,", ",outer,1,"), "t.csv", 10), InputError,
                   "t.csv: line 2: 23 columns, the header has 22");
}

TEST(MapView, MissingThreeJsNamesTheFileAndThePackage) {
  const graspmap::map::GraspMap m = graspmap::test::makeTestMap(13);
  ViewInput in;
  in.map = &m;
  EXPECT_THROW_MSG((void)graspmap::io::viewFiles(in, "/nonexistent/three"), InputError,
                   "/nonexistent/three/build/three.min.js: three.js file not found (install Debian's libjs-three");
}

TEST(MapView, PageFilesAreTheEmbeddedSourcesAndThreeJsIsCopiedWithItsLicence) {
  const auto page = graspmap::io::viewPageFiles();
  ASSERT_EQ(page.size(), 2u);
  EXPECT_EQ(page[0].second, graspmap::readFile(graspmap::test::sourceDir() + "/lib/io/viewer/index.html"));
  EXPECT_EQ(page[1].second, graspmap::readFile(graspmap::test::sourceDir() + "/lib/io/viewer/viewer.js"));
  const std::string three = graspmap::io::defaultThreeJsDirectory();
  if (!std::filesystem::exists(three + "/build/three.min.js"))
    GTEST_SKIP() << three << " has no three.js (apt-get install libjs-three; scripts/setup.sh installs it)";
  const graspmap::map::GraspMap m = graspmap::test::makeTestMap(14);
  ViewInput in;
  in.map = &m;
  const auto files = graspmap::io::viewFiles(in, three);
  std::vector<std::string> names;
  for (const auto& f : files) names.push_back(f.first);
  EXPECT_EQ(names, (std::vector<std::string>{"index.html", "viewer.js", "data.js", "three.min.js", "OrbitControls.js",
                                             "LICENSE-three.txt"}));
  EXPECT_EQ(files[3].second, graspmap::readFile(three + "/build/three.min.js"));
  EXPECT_NE(files[5].second.find("MIT"), std::string::npos);
}

}  // namespace
