#include "graspmap/io/map_export.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "map_fixtures.hpp"
#include "test_helpers.hpp"

using graspmap::io::diffMaps;
using graspmap::io::DiffOptions;
using graspmap::map::GraspMap;
using graspmap::test::makeTestMap;

namespace {

constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// Tolerances of 1e-6 for epsilon and for the other values: the mutations below are 1e-5 (over)
/// or 1e-7 (under).
DiffOptions tolerant() {
  DiffOptions o;
  o.tolerance_epsilon = 1e-6;
  o.tolerance_value = 1e-6;
  return o;
}

bool names(const graspmap::io::DiffResult& r, const std::string& what) {
  return graspmap::json::Value(r.details).dump(-1).find("\"what\":\"" + what + "\"") != std::string::npos;
}

std::size_t firstVoxel(const GraspMap& m, bool valid) {
  for (std::size_t v = 0; v < m.dims.size(); ++v)
    if ((m.voxel_count[v] > 0) == valid) return v;
  ADD_FAILURE() << "no " << (valid ? "valid" : "empty") << " voxel";
  return 0;
}

struct Mutation {
  const char* name;
  const char* what;                             ///< the "what" of the reported difference
  std::function<void(GraspMap&, float)> apply;  ///< changes one stored value by about `d`
  bool floating = true;                         ///< a float value (tolerance applies), else exact
};

/// One mutation per stored field.
std::vector<Mutation> everyField() {
  return {
      {"epsilon", "epsilon", [](GraspMap& m, float d) { m.poses[0].epsilon += d; }},
      {"orientation w", "orientation", [](GraspMap& m, float d) { m.poses[0].orientation.w() += d; }},
      {"orientation z", "orientation", [](GraspMap& m, float d) { m.poses[1].orientation.z() += d; }},
      {"position", "position", [](GraspMap& m, float d) { m.poses[2].position.y() += d; }},
      {"ricr_area", "ricr_area", [](GraspMap& m, float d) { m.poses[0].ricr_area[2] += d; }},
      {"q_goal", "q_goal", [](GraspMap& m, float d) { m.poses[0].q_goal[8] += d; }},
      {"nearest distance", "nearest distance",
       [](GraspMap& m, float d) { m.nearest_distance[firstVoxel(m, false)] += d; }},
      {"zone_inscribed", "zones", [](GraspMap& m, float d) { m.zone_inscribed += d; }},
      {"zone_circumscribed", "zones", [](GraspMap& m, float d) { m.zone_circumscribed += d; }},
      {"centre of mass", "object", [](GraspMap& m, float d) { m.object.center_of_mass.x() += d; }},
      {"gravity", "object", [](GraspMap& m, float d) { m.object.gravity.y() += d; }},
      {"cylinder radius", "object", [](GraspMap& m, float d) { m.object.cylinder_radius += d; }},
      {"cylinder h_top", "object", [](GraspMap& m, float d) { m.object.cylinder_h_top += d; }},
      {"cylinder h_bottom", "object", [](GraspMap& m, float d) { m.object.cylinder_h_bottom += d; }},
      {"bbox_min", "object", [](GraspMap& m, float d) { m.object.bbox_min.z() += d; }},
      {"bbox_max", "object", [](GraspMap& m, float d) { m.object.bbox_max.x() += d; }},
      {"torque scale", "object", [](GraspMap& m, float d) { m.object.torque_scale += d; }},
      {"sample point", "object", [](GraspMap& m, float d) { m.object.sample_points[1].z() += d; }},
      {"sample normal", "object", [](GraspMap& m, float d) { m.object.sample_normals[0].y() += d; }},
      {"hand tcp", "hand", [](GraspMap& m, float d) { m.hand.tcp.z() += d; }},
      {"proxy sphere", "hand", [](GraspMap& m, float d) { m.hand.proxy_spheres[1].w() += d; }},
      // Exact values (indices, counts, names, grid): any change differs.
      {"ricr_samples", "ricr_samples", [](GraspMap& m, float) { m.poses[0].ricr_samples[1] += 1; }, false},
      {"contacts", "contacts", [](GraspMap& m, float) { m.poses[1].contacts[0] ^= 1u; }, false},
      {"nearest", "nearest",
       [](GraspMap& m, float) {
         const std::size_t e = firstVoxel(m, false);
         m.nearest[e] = static_cast<std::int32_t>(firstVoxel(m, true)) +
                        (m.nearest[e] == static_cast<std::int32_t>(firstVoxel(m, true)) ? 1 : 0);
       },
       false},
      {"pose count", "pose count",
       [](GraspMap& m, float) {
         const std::size_t v = firstVoxel(m, true);
         m.voxel_count[v] -= 1;
       },
       false},
      {"first pose of an empty voxel", "first pose",
       [](GraspMap& m, float) { m.voxel_first[firstVoxel(m, false)] = 7; }, false},
      {"sample count", "object", [](GraspMap& m, float) { m.object.sample_points.pop_back(); }, false},
      {"hand name", "hand", [](GraspMap& m, float) { m.hand.name = "other_hand"; }, false},
      {"proxy sphere count", "hand", [](GraspMap& m, float) { m.hand.proxy_spheres.pop_back(); }, false},
      {"finger names", "fingers", [](GraspMap& m, float) { m.fingers[2] = "ring"; }, false},
      {"finger dofs", "fingers",
       [](GraspMap& m, float) {
         m.finger_dofs = {4, 3, 2};
       },
       false},
      {"sigma", "grid", [](GraspMap& m, float) { m.sigma = std::nextafter(m.sigma, 1.0); }, false},
      {"origin", "grid", [](GraspMap& m, float) { m.origin.z() = std::nextafter(m.origin.z(), 1.0); }, false},
      {"dims", "grid", [](GraspMap& m, float) { m.dims.nz += 1; }, false},
      {"provenance value", "provenance", [](GraspMap& m, float) { m.provenance[2].second = "0.03"; }, false},
      {"provenance key", "provenance", [](GraspMap& m, float) { m.provenance.emplace_back("extra", "1"); }, false},
  };
}

}  // namespace

TEST(MapDiff, EqualMapsAreEqual) {
  const GraspMap a = makeTestMap(31);
  const auto r = diffMaps(a, a, DiffOptions{});
  EXPECT_TRUE(r.equal);
  EXPECT_EQ(r.differences, 0u);
  EXPECT_TRUE(r.details.empty());
  // tool.version never counts; with ignore_provenance nothing in the provenance does.
  GraspMap b = a;
  b.provenance.emplace_back("tool.version", "9.9");
  EXPECT_TRUE(diffMaps(a, b, DiffOptions{}).equal);
  b.provenance[0].second = "other";
  DiffOptions ignore;
  ignore.ignore_provenance = true;
  EXPECT_TRUE(diffMaps(a, b, ignore).equal);
}

// Every stored field, changed by a little more than the tolerance (or at all, for exact values),
// makes the maps different, both ways round; a float change below the tolerance does not.
TEST(MapDiff, EveryFieldIsCompared) {
  const GraspMap a = makeTestMap(32);
  for (const auto& mut : everyField()) {
    SCOPED_TRACE(mut.name);
    GraspMap b = a;
    mut.apply(b, 1e-5f);
    const auto r = diffMaps(a, b, tolerant());
    EXPECT_FALSE(r.equal);
    EXPECT_GE(r.differences, 1u);
    EXPECT_TRUE(names(r, mut.what)) << graspmap::json::Value(r.details).dump(-1);
    EXPECT_FALSE(diffMaps(b, a, tolerant()).equal);
    if (mut.floating) {
      GraspMap c = a;
      mut.apply(c, 1e-7f);
      const auto under = diffMaps(a, c, tolerant());
      EXPECT_TRUE(under.equal) << graspmap::json::Value(under.details).dump(-1);
      // With the default tolerances (0 for values) the smallest change differs.
      if (std::string(mut.what) != "epsilon") {
        EXPECT_FALSE(diffMaps(a, c, DiffOptions{}).equal);
      }
    }
  }
}

// NaN is different from every value, NaN included, whatever the tolerance.
TEST(MapDiff, NanIsDifferentFromEverythingItselfIncluded) {
  const GraspMap a = makeTestMap(33);
  DiffOptions huge;
  huge.tolerance_epsilon = huge.tolerance_value = 1e30;
  const std::function<void(GraspMap&)> nans[] = {
      [](GraspMap& m) { m.poses[0].epsilon = kNanF; },
      [](GraspMap& m) { m.poses[0].orientation.x() = kNanF; },
      [](GraspMap& m) { m.poses[0].position.x() = kNanF; },
      [](GraspMap& m) { m.poses[0].ricr_area[0] = kNanF; },
      [](GraspMap& m) { m.poses[0].q_goal[0] = kNanF; },
      [](GraspMap& m) { m.nearest_distance[0] = kNanF; },
      [](GraspMap& m) { m.zone_inscribed = kNan; },
      [](GraspMap& m) { m.zone_circumscribed = kNan; },
      [](GraspMap& m) { m.object.torque_scale = kNan; },
      [](GraspMap& m) { m.object.gravity.z() = kNan; },
      [](GraspMap& m) { m.object.sample_normals[0].x() = kNanF; },
      [](GraspMap& m) { m.hand.tcp.x() = kNan; },
      [](GraspMap& m) { m.hand.proxy_spheres[0].w() = kNanF; },
      [](GraspMap& m) { m.sigma = kNan; },
      [](GraspMap& m) { m.origin.x() = kNan; },
  };
  int i = 0;
  for (const auto& set : nans) {
    SCOPED_TRACE("case " + std::to_string(i++));
    GraspMap b = a;
    set(b);
    EXPECT_FALSE(diffMaps(a, b, huge).equal);  // NaN against a value
    EXPECT_FALSE(diffMaps(b, a, huge).equal);
    EXPECT_FALSE(diffMaps(b, b, huge).equal);  // NaN against NaN
    EXPECT_EQ(diffMaps(b, b, huge).differences, 1u);
  }
  // Equal infinities are equal, opposite ones differ.
  GraspMap inf = a, neg = a;
  inf.zone_circumscribed = std::numeric_limits<double>::infinity();
  neg.zone_circumscribed = -std::numeric_limits<double>::infinity();
  EXPECT_TRUE(diffMaps(inf, inf, DiffOptions{}).equal);
  EXPECT_FALSE(diffMaps(inf, neg, huge).equal);
}

// Differences are counted in full, details stop at 20; a NaN detail is written as null.
TEST(MapDiff, DetailsAreCappedAndNanIsNull) {
  const GraspMap a = makeTestMap(34);
  GraspMap b = a;
  for (auto& p : b.poses) p.epsilon = kNanF;
  const auto r = diffMaps(a, b, DiffOptions{});
  EXPECT_EQ(r.differences, a.poses.size());
  EXPECT_EQ(r.details.size(), 20u);
  EXPECT_NE(graspmap::json::Value(r.details).dump(-1).find("\"b\":null"), std::string::npos);
}

// ---- Exports (posesCsv, voxelsCsv, mapPly) -------------------------------------------------------

namespace {

std::vector<std::vector<std::string>> csvRows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    std::vector<std::string> cells;
    std::size_t a = 0;
    while (true) {
      const std::size_t comma = line.find(',', a);
      cells.push_back(line.substr(a, comma == std::string::npos ? std::string::npos : comma - a));
      if (comma == std::string::npos) break;
      a = comma + 1;
    }
    rows.push_back(cells);
    start = end == std::string::npos ? text.size() : end + 1;
  }
  return rows;
}

template <typename T>
T at(const std::string& bytes, std::size_t pos) {
  T v;
  std::memcpy(&v, bytes.data() + pos, sizeof v);
  return v;
}

}  // namespace

TEST(MapExport, PosesCsvHasOneRowPerPoseWithEveryColumnOfItsHeader) {
  const GraspMap m = makeTestMap(3);
  const auto rows = csvRows(graspmap::io::posesCsv(m));
  ASSERT_EQ(rows.size(), m.poses.size() + 1);
  const auto& header = rows[0];
  EXPECT_EQ(header[0], "i");
  EXPECT_EQ(header[10], "epsilon");
  EXPECT_EQ(header[11], "ricr_thumb");
  // 11 + ricr, area per finger + 9 joints + 7 contact columns per finger + pose and TCP.
  EXPECT_EQ(header.size(), 11u + 3 + 3 + 9 + 3 * 7 + 4);
  for (std::size_t p = 0; p < m.poses.size(); ++p) {
    const auto& row = rows[p + 1];
    ASSERT_EQ(row.size(), header.size()) << "pose " << p;
    EXPECT_EQ(std::stoul(row[header.size() - 4]), p);  // the pose column
    EXPECT_FLOAT_EQ(std::stof(row[10]), m.poses[p].epsilon);
    EXPECT_FLOAT_EQ(std::stof(row[3]), m.poses[p].position.x());
    EXPECT_EQ(std::stoul(row[11]), m.poses[p].ricr_samples[0]);
  }
  // The voxel of a pose: its ijk and its position (the voxel centre in the test map).
  const auto ijk = m.dims.ijk(m.dims.index(std::stoi(rows[1][0]), std::stoi(rows[1][1]), std::stoi(rows[1][2])));
  EXPECT_NEAR(m.voxelCenter(m.dims.index(ijk[0], ijk[1], ijk[2])).x(), std::stod(rows[1][3]), 1e-7);
}

TEST(MapExport, VoxelsCsvGivesEveryVoxelItsNearestValidVoxelAndTheDistanceBetweenCentres) {
  const GraspMap m = makeTestMap(4);
  const auto rows = csvRows(graspmap::io::voxelsCsv(m));
  ASSERT_EQ(rows.size(), m.dims.size() + 1);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"i", "j", "k", "valid", "ni", "nj", "nk", "distance"}));
  for (std::size_t v = 0; v < m.dims.size(); ++v) {
    const auto& r = rows[v + 1];
    const std::size_t self = m.dims.index(std::stoi(r[0]), std::stoi(r[1]), std::stoi(r[2]));
    EXPECT_EQ(self, v);
    EXPECT_EQ(r[3], m.voxel_count[v] > 0 ? "1" : "0");
    const std::size_t nearest = m.dims.index(std::stoi(r[4]), std::stoi(r[5]), std::stoi(r[6]));
    EXPECT_GT(m.voxel_count[nearest], 0u);
    EXPECT_NEAR(std::stod(r[7]), (m.voxelCenter(v) - m.voxelCenter(nearest)).norm(), 1e-7);
    if (m.voxel_count[v] > 0) {
      EXPECT_EQ(std::stod(r[7]), 0.0);
    }
  }
}

TEST(MapExport, PlyHoldsTheValidVoxelCentresWithTheirBestPosesValues) {
  const GraspMap m = makeTestMap(5);
  for (const auto color : {graspmap::io::ExportColor::Ricr, graspmap::io::ExportColor::Epsilon}) {
    const std::string ply = graspmap::io::mapPly(m, color);
    const std::string end = "end_header\n";
    const std::size_t body = ply.find(end) + end.size();
    ASSERT_NE(body, std::string::npos + end.size());
    EXPECT_NE(ply.find("element vertex " + std::to_string(m.validVoxels()) + "\n"), std::string::npos);
    constexpr std::size_t kVertex = 3 * 4 + 3 + 3 * 4;  // xyz, rgb, quality, scalar_ricr, scalar_epsilon
    ASSERT_EQ(ply.size() - body, m.validVoxels() * kVertex);
    std::size_t i = 0;
    for (std::size_t v = 0; v < m.dims.size(); ++v) {
      if (m.voxel_count[v] == 0) continue;
      const std::size_t at0 = body + i++ * kVertex;
      EXPECT_FLOAT_EQ(at<float>(ply, at0), static_cast<float>(m.voxelCenter(v).x()));
      double best_ricr = 0, best_eps = 0;
      for (std::uint32_t p = m.voxel_first[v]; p < m.voxel_first[v] + m.voxel_count[v]; ++p) {
        double s = 0;
        for (auto x : m.poses[p].ricr_samples) s += x;
        best_ricr = std::max(best_ricr, s);
        best_eps = std::max(best_eps, static_cast<double>(m.poses[p].epsilon));
      }
      const float quality = at<float>(ply, at0 + 15), ricr = at<float>(ply, at0 + 19), eps = at<float>(ply, at0 + 23);
      EXPECT_FLOAT_EQ(ricr, static_cast<float>(best_ricr));
      EXPECT_FLOAT_EQ(eps, static_cast<float>(best_eps));
      EXPECT_EQ(quality, color == graspmap::io::ExportColor::Ricr ? ricr : eps);
    }
  }
}

TEST(MapDiff, NegativeOrNanTolerancesAreRefusedNamingFieldAndValue) {
  const GraspMap m = makeTestMap(1);
  DiffOptions o;
  o.tolerance_epsilon = -1e-9;
  EXPECT_THROW_MSG((void)diffMaps(m, m, o), graspmap::InputError, "diff.tolerance_epsilon = -1e-09: must be >= 0");
  o = DiffOptions{};
  o.tolerance_value = kNan;
  EXPECT_THROW_MSG(o.validate(), graspmap::InputError, "diff.tolerance_value = nan: must be >= 0");
  EXPECT_NO_THROW(DiffOptions{}.validate());
}

namespace {

/// Records of RFC 4180 CSV: quoted fields may hold commas, doubled quotes and line breaks.
std::vector<std::vector<std::string>> rfc4180Rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      rows.back().push_back(cell);
      cell.clear();
      rows.emplace_back();
    } else {
      cell += c;
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

}  // namespace

// Finger names with a comma, a quote or a newline keep the header one record with one column per
// value (quoted per RFC 4180).
TEST(MapExport, PosesCsvHeaderQuotesFingerNamesThatWouldSplitIt) {
  GraspMap m = makeTestMap(3);
  m.fingers = {"thumb,left", "in\"dex", "mid\ndle"};
  const auto rows = rfc4180Rows(graspmap::io::posesCsv(m));
  ASSERT_EQ(rows.size(), m.poses.size() + 1);
  for (std::size_t r = 1; r < rows.size(); ++r) EXPECT_EQ(rows[r].size(), rows[0].size()) << r;
  const auto& h = rows[0];
  for (const char* name : {"ricr_thumb,left", "area_in\"dex", "q_mid\ndle_2", "cnz_mid\ndle"})
    EXPECT_EQ(std::count(h.begin(), h.end(), std::string(name)), 1) << name;
}
