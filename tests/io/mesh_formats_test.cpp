// The own PLY, OFF and OBJ readers: one mesh written in every encoding reads back identically;
// truncations at every byte, huge declared counts, long face lists and bad indices are refused
// with a message (never a signal, never an allocation the file does not justify).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "graspmap/core/error.hpp"
#include "graspmap/io/object_io.hpp"
#include "graspmap/object/mesh.hpp"
#include "test_helpers.hpp"

using namespace graspmap;
using graspmap::test::TempDir;

namespace {

/// A unit cube with quads (8 vertices, 6 quads = 12 triangles), outward.
const double kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const int kQuads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};

std::string asciiPly(bool normals = false, const char* normal_names = "nx ny nz") {
  std::string s =
      "ply\nformat ascii 1.0\ncomment a cube\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) {
    std::string n(normal_names);
    std::size_t a = 0;
    for (int k = 0; k < 3; ++k) {
      const std::size_t b = n.find(' ', a);
      s += "property float " + n.substr(a, b - a) + "\n";
      a = b + 1;
    }
  }
  s += normals ? "end_header\n" : "element face 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : kCube) {
    s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]);
    s += normals ? " -0.52 -0.56 -0.64\n" : "\n";
  }
  if (!normals)
    for (const auto& q : kQuads)
      s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
           std::to_string(q[3]) + "\n";
  return s;
}

template <class T>
void put(std::string& s, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if (big) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof b);
}

std::string binaryPly(bool big) {
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 8\nproperty double x\nproperty double y\nproperty double z\n"
                  "element face 6\nproperty list uchar uint vertex_indices\nend_header\n";
  for (const auto& v : kCube)
    for (double c : v) put<double>(s, c, big);
  for (const auto& q : kQuads) {
    put<std::uint8_t>(s, 4, big);
    for (int i : q) put<std::uint32_t>(s, static_cast<std::uint32_t>(i), big);
  }
  return s;
}

std::string off(const std::string& keyword = "OFF") {
  std::string s = "# a cube\n" + keyword + "\n# counts follow\n8 6 12\n";
  for (const auto& v : kCube) {
    s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]);
    s += keyword.find('C') != std::string::npos ? " 0.5 0.5 0.5 1\n" : "\n";
    s += "# a comment inside the body\n";
  }
  for (const auto& q : kQuads)
    s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
         std::to_string(q[3]) + " 255 0 0\n";
  return s;
}

std::string obj() {
  std::string s = "# a cube\no cube\n";
  for (const auto& v : kCube)
    s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  s += "vt 0 0\nvn 0 0 1\ns off\n";
  for (const auto& q : kQuads) {
    s += "f";
    for (int i : q) s.append(" ").append(std::to_string(i + 1)).append("/1/1");  // append: GCC 12 -Wrestrict
    s += "\n";
  }
  return s;
}

void expectCube(const object::TriangleMesh& m, const std::string& what) {
  ASSERT_EQ(m.vertices.size(), 8u) << what;
  ASSERT_EQ(m.faces.size(), 12u) << what;
  for (int v = 0; v < 8; ++v)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.vertices[v][k], kCube[v][k]) << what;
  for (int q = 0; q < 6; ++q) {  // fan triangulation (0,1,2), (0,2,3)
    const std::array<std::uint32_t, 3> a{std::uint32_t(kQuads[q][0]), std::uint32_t(kQuads[q][1]),
                                         std::uint32_t(kQuads[q][2])};
    const std::array<std::uint32_t, 3> b{std::uint32_t(kQuads[q][0]), std::uint32_t(kQuads[q][2]),
                                         std::uint32_t(kQuads[q][3])};
    EXPECT_EQ(m.faces[2 * q], a) << what;
    EXPECT_EQ(m.faces[2 * q + 1], b) << what;
  }
  const object::MeshTopology t = object::analyseTopology(m);
  EXPECT_TRUE(t.watertight()) << what;
}

}  // namespace

TEST(MeshFormats, OneCubeInEveryEncodingReadsBackIdentically) {
  expectCube(io::parseMesh(asciiPly(), "ply", "a.ply"), "ascii ply");
  expectCube(io::parseMesh(binaryPly(false), "ply", "le.ply"), "binary little-endian ply");
  expectCube(io::parseMesh(binaryPly(true), "ply", "be.ply"), "binary big-endian ply");
  expectCube(io::parseMesh(off(), "off", "a.off"), "off with comments");
  expectCube(io::parseMesh(off("COFF"), "off", "c.off"), "coff with colours");
  expectCube(io::parseMesh(off("NOFF"), "off", "n.off"), "noff");
  expectCube(io::parseMesh(obj(), "obj", "a.obj"), "obj with v/vt/vn");
  std::string rel = obj();
  // Relative indices: -8 is the first of the 8 vertices defined so far.
  rel += "f -8 -5 -6 -7\n";
  const object::TriangleMesh m = io::parseMesh(rel, "obj", "rel.obj");
  ASSERT_EQ(m.faces.size(), 14u);
  EXPECT_EQ(m.faces[12], (std::array<std::uint32_t, 3>{0, 3, 2}));
}

TEST(MeshFormats, EveryTruncationIsRefusedWithAMessage) {
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{{"ascii.ply", asciiPly()},
                                                                                    {"le.ply", binaryPly(false)},
                                                                                    {"be.ply", binaryPly(true)},
                                                                                    {"a.off", off()},
                                                                                    {"a.obj", obj()}}) {
    const std::string ext = name.substr(name.size() - 3);
    int refused = 0, read = 0;
    for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
      try {
        const object::TriangleMesh m = io::parseMesh(bytes.substr(0, cut), ext, name);
        // A cut of a text format in its last line's optional tail (a colour, the newline) leaves
        // the whole mesh; no cut may lose a face silently.
        ++read;
        if (ext != "obj") {
          EXPECT_EQ(m.faces.size(), 12u) << name << " cut at " << cut;
        }
      } catch (const InputError& e) {
        ++refused;
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
    }
    if (name != "ascii.ply" && name != "a.off" && ext != "obj") {  // binary: every cut
      EXPECT_EQ(read, 0) << name;
    }
    EXPECT_GT(refused, 0) << name;
  }
}

TEST(MeshFormats, DeclaredCountsMustFitTheFile) {
  const std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  EXPECT_THROW_MSG((void)io::parseMesh(huge + std::string(20, '\0'), "ply", "huge.ply"), InputError, "limit");
  io::LoadLimits big;
  big.max_vertices = std::size_t{1} << 40;
  EXPECT_THROW_MSG((void)io::parseMesh(huge + std::string(20, '\0'), "ply", "huge.ply", big), InputError,
                   "4000000000 vertex elements but only 20 bytes");
  EXPECT_THROW_MSG((void)io::parseMesh("OFF\n900000 900000 0\n0 0 0\n", "off", "huge.off"), InputError,
                   "only 2 lines follow");
  // A face list of 255 indices whose data is missing; then the same face complete: 253 triangles.
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 255\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 255; ++i) {
    const double a = 2 * 3.14159265358979 * i / 255;
    put<float>(ply, static_cast<float>(std::cos(a)), false);
    put<float>(ply, static_cast<float>(std::sin(a)), false);
    put<float>(ply, 0.0f, false);
  }
  put<std::uint8_t>(ply, 255, false);
  EXPECT_THROW_MSG((void)io::parseMesh(ply, "ply", "list.ply"), InputError, "truncated");
  for (int i = 0; i < 255; ++i) put<std::int32_t>(ply, i, false);
  const object::TriangleMesh disc = io::parseMesh(ply, "ply", "list.ply");
  EXPECT_EQ(disc.faces.size(), 253u);
}

TEST(MeshFormats, BadIndicesAndSyntaxAreRefused) {
  std::string bad_off = off();
  const std::size_t f = bad_off.find("\n4 0 3 2 1");
  bad_off.replace(f, 10, "\n4 0 3 2 8");
  EXPECT_THROW_MSG((void)io::parseMesh(bad_off, "off", "idx.off"), InputError,
                   "vertex index 8 out of range (8 vertices)");
  EXPECT_THROW_MSG((void)io::parseMesh("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n", "off", "extra.off"),
                   InputError, "data after the declared 1 faces");
  EXPECT_THROW_MSG((void)io::parseMesh("4OFF\n", "off", "four.off"), InputError, "4-D or n-D");
  EXPECT_THROW_MSG((void)io::parseMesh("OFF BINARY\n", "off", "bin.off"), InputError, "binary OFF");
  EXPECT_THROW_MSG((void)io::parseMesh("OFF\n3 1 0\n0 0 0\n1 0 0x\n0 1 0\n3 0 1 2\n", "off", "num.off"), InputError,
                   "num.off: OFF line 4: vertex 1 needs three numbers");
  EXPECT_THROW_MSG((void)io::parseMesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "obj", "idx.obj"), InputError,
                   "vertex index 4 out of range (3 vertices)");
  EXPECT_THROW_MSG((void)io::parseMesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "obj", "zero.obj"), InputError,
                   "is not a vertex index");
  EXPECT_THROW_MSG((void)io::parseMesh("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "obj", "two.obj"), InputError,
                   "3 or more vertices");
  std::string ply = asciiPly();
  ply.replace(ply.find("4 0 3 2 1"), 9, "4 0 3 2 9");
  EXPECT_THROW_MSG((void)io::parseMesh(ply, "ply", "idx.ply"), InputError, "PLY face 0: vertex index 9 out of range");
  std::string huge_index = asciiPly();
  huge_index.replace(huge_index.find("4 0 3 2 1"), 9, "4 0 3 2 9223372036854775807");
  EXPECT_THROW_MSG((void)io::parseMesh(huge_index, "ply", "big.ply"), InputError,
                   "9223372036854775807 is out of range for its declared type");
  std::string trailing = asciiPly() + "1 2 3\n";
  EXPECT_THROW_MSG((void)io::parseMesh(trailing, "ply", "more.ply"), InputError,
                   "data after its last declared element");
  std::string badprop = asciiPly();
  badprop.replace(badprop.find("property float x"), 16, "property quad x");
  EXPECT_THROW_MSG((void)io::parseMesh(badprop, "ply", "type.ply"), InputError,
                   "PLY header line 5: unknown type 'quad'");
}

TEST(MeshFormats, PlyCloudNormalsUnderEitherName) {
  TempDir dir;
  for (const char* names : {"nx ny nz", "normal_x normal_y normal_z"}) {
    const object::PointCloud c = io::readCloud(dir.write("cloud.ply", asciiPly(true, names)));
    ASSERT_EQ(c.points.size(), 8u) << names;
    ASSERT_EQ(c.normals.size(), 8u) << names;
    // Normals are stored as given (the cloud model normalises them).
    EXPECT_FLOAT_EQ(static_cast<float>(c.normals[3].x()), -0.52f) << names;
    EXPECT_FLOAT_EQ(static_cast<float>(c.normals[3].z()), -0.64f) << names;
  }
}

TEST(MeshFormats, TwoCubesSharingAnEdgeHaveOneTopologyInEveryFormat) {
  // Two 5 cm cubes touching along the edge x = y = 5 cm (each has its own 8 vertices): as indexed
  // both are closed, so the file's indexing is kept (docs/object-model.md, welding rule) whether
  // the file is PLY, OFF or OBJ.
  TempDir dir;
  std::string o = "", p = "", fo = "";
  std::vector<std::array<double, 3>> vs;
  for (int c = 0; c < 2; ++c)
    for (const auto& v : kCube) vs.push_back({0.05 * (v[0] + c), 0.05 * (v[1] + c), 0.05 * v[2]});
  p = "ply\nformat ascii 1.0\nelement vertex 16\nproperty double x\nproperty double y\nproperty double z\nelement face "
      "12\n"
      "property list uchar int vertex_indices\nend_header\n";
  fo = "OFF\n16 12 0\n";
  for (const auto& v : vs) {
    const std::string l = std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
    o += "v " + l;
    p += l;
    fo += l;
  }
  for (int c = 0; c < 2; ++c)
    for (const auto& q : kQuads) {
      std::string l;
      for (int i : q) l.append(" ").append(std::to_string(i + 8 * c));
      p += "4" + l + "\n";
      fo += "4" + l + "\n";
      o += "f";
      for (int i : q) o.append(" ").append(std::to_string(i + 8 * c + 1));
      o += "\n";
    }
  std::vector<object::ObjectModel> models;
  for (const auto& [name, text] :
       std::vector<std::pair<std::string, std::string>>{{"two.ply", p}, {"two.off", fo}, {"two.obj", o}}) {
    models.push_back(io::loadObject(dir.write(name, text), {}));
    EXPECT_TRUE(models.back().topology->watertight()) << name;
    EXPECT_EQ(models.back().topology->non_manifold_edges, 0u) << name;
    EXPECT_NEAR(models.back().volume.value_or(0.0), 2.0 * 0.05 * 0.05 * 0.05, 1e-15) << name;
  }
}

// A UTF-8 byte order mark before the first vertex (written by editors on Windows) is skipped, not
// glued onto the first keyword: the cube keeps all 8 vertices.
TEST(MeshFormats, AByteOrderMarkBeforeTheFirstLineIsSkipped) {
  const std::string bom = "\xEF\xBB\xBF";
  std::string text = obj();
  text.erase(0, text.find("v "));  // the first vertex on the very first line, right after the mark
  expectCube(io::parseMesh(bom + text, "obj", "bom.obj"), "obj with a byte order mark");
  expectCube(io::parseMesh(bom + off(), "off", "bom.off"), "off with a byte order mark");
}

// A cylinder whose caps are single 8,000-gons: every cap is cut into n - 2 triangles that cover it
// exactly (their areas sum to the polygon's), keep its winding, and meet few others at any vertex
// (a fan from the first vertex put all 7,998 there, which made the self-intersection test
// quadratic: 17.5 s of CPU in `object info`).
TEST(MeshFormats, LargePolygonsAreCutIntoAStripThatCoversThem) {
  const int n = 8000;
  const double r = 0.03, h = 0.1, pi = 3.14159265358979323846;
  std::string text;
  for (double z : {0.0, h})
    for (int i = 0; i < n; ++i) {
      char line[96];
      std::snprintf(line, sizeof line, "v %.12f %.12f %.3f\n", r * std::cos(2 * pi * i / n),
                    r * std::sin(2 * pi * i / n), z);
      text += line;
    }
  text += "f";
  for (int i = n; i >= 1; --i) text.append(" ").append(std::to_string(i));  // bottom, seen from below
  text += "\nf";
  for (int i = 1; i <= n; ++i) text.append(" ").append(std::to_string(n + i));  // append: GCC 12 -Wrestrict
  text += "\n";
  const object::TriangleMesh m = io::parseMesh(text, "obj", "cyl.obj");
  ASSERT_EQ(m.faces.size(), 2u * (n - 2));
  const double polygon = 0.5 * n * r * r * std::sin(2 * pi / n);
  std::vector<int> degree(2 * n, 0);
  for (int cap = 0; cap < 2; ++cap) {
    double area = 0.0;
    for (std::size_t f = cap * (n - 2); f < (cap + 1) * static_cast<std::size_t>(n - 2); ++f) {
      const auto& t = m.faces[f];
      const Eigen::Vector3d normal = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
      EXPECT_GT(cap == 0 ? -normal.z() : normal.z(), 0.0) << "face " << f << " keeps the polygon's winding";
      area += 0.5 * normal.norm();
      for (auto v : t) ++degree[v];
    }
    EXPECT_NEAR(area, polygon, 1e-12) << "cap " << cap;
  }
  EXPECT_LE(*std::max_element(degree.begin(), degree.end()), 4);
  // Small polygons are fanned as before: a quad's diagonal from its first vertex.
  const object::TriangleMesh quad = io::parseMesh("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", "obj", "q.obj");
  ASSERT_EQ(quad.faces.size(), 2u);
  EXPECT_EQ(quad.faces[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}
