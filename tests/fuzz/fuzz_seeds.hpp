#pragma once
// Valid seed inputs of the fuzzer (a unit cube in every mesh encoding, small point clouds, a
// contact file) and map-file surgery: rebuilding a map file with one section replaced and every
// checksum recomputed, for mutants that reach the content checks behind the checksums.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_mutator.hpp"
#include "graspmap/core/random.hpp"
#include "graspmap/map/map_file.hpp"

namespace graspmap::fuzz {

// ---------------------------------------------------------------------------------------------
// Meshes: a unit cube, 8 vertices, 6 quads (12 triangles), outward

inline constexpr double kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                       {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
inline constexpr int kQuads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                     {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};

template <class T>
void put(std::string& s, T v, bool big = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);
  if (big) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof b);
}

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

inline std::string cubePlyAscii() {
  std::string s =
      "ply\nformat ascii 1.0\ncomment a unit cube\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : kCube) s += num(v[0]) + " " + num(v[1]) + " " + num(v[2]) + "\n";
  for (const auto& q : kQuads)
    s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
         std::to_string(q[3]) + "\n";
  return s;
}

/// Binary PLY: double coordinates and uchar/uint lists, or float and uchar/int with a second list
/// property (texture coordinates) after the indices.
inline std::string cubePlyBinary(bool big, bool with_extra_list = false) {
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") + " 1.0\n";
  s += with_extra_list ? "element vertex 8\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                       : "element vertex 8\nproperty double x\nproperty double y\nproperty double z\n";
  s += with_extra_list ? "element face 6\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                       : "element face 6\nproperty list uchar uint vertex_indices\n";
  s += "end_header\n";
  for (const auto& v : kCube) {
    for (double c : v) {
      if (with_extra_list)
        put<float>(s, static_cast<float>(c), big);
      else
        put<double>(s, c, big);
    }
    if (with_extra_list) put<std::uint8_t>(s, 200, big);
  }
  for (const auto& q : kQuads) {
    put<std::uint8_t>(s, 4, big);
    for (int i : q) put<std::uint32_t>(s, static_cast<std::uint32_t>(i), big);
    if (with_extra_list) {
      put<std::uint8_t>(s, 2, big);
      put<float>(s, 0.25f, big);
      put<float>(s, 0.75f, big);
    }
  }
  return s;
}

inline std::string cubeOff(bool colours = false) {
  std::string s = colours ? "COFF\n" : "# a unit cube\nOFF\n8 6 12\n";
  if (colours) s += "8 6 0\n";
  for (const auto& v : kCube) {
    s += num(v[0]) + " " + num(v[1]) + " " + num(v[2]);
    s += colours ? " 0.5 0.5 0.5 1\n" : "\n";
  }
  for (const auto& q : kQuads)
    s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
         std::to_string(q[3]) + (colours ? " 255 0 0\n" : "\n");
  return s;
}

inline std::string cubeObj(bool slashes = false) {
  std::string s = "# a unit cube\no cube\n";
  for (const auto& v : kCube) s += "v " + num(v[0]) + " " + num(v[1]) + " " + num(v[2]) + "\n";
  s += "vn 0 0 1\nvt 0.5 0.5\ns off\n";
  for (std::size_t f = 0; f < 6; ++f) {
    s += "f";
    for (int i : kQuads[f]) {
      s += ' ';
      s += std::to_string(slashes ? i - 8 : i + 1);  // negative (relative) indices with slashes
      if (slashes) s += "/1/1";
    }
    s += "\n";
  }
  return s;
}

/// The cube's 12 triangles with their normals.
inline std::vector<std::array<std::array<double, 3>, 4>> cubeTriangles() {
  std::vector<std::array<std::array<double, 3>, 4>> out;
  for (const auto& q : kQuads) {
    for (int t = 0; t < 2; ++t) {
      const int a = q[0], b = q[1 + t], c = q[2 + t];
      std::array<double, 3> u{}, w{}, n{};
      for (int k = 0; k < 3; ++k) {
        u[k] = kCube[b][k] - kCube[a][k];
        w[k] = kCube[c][k] - kCube[a][k];
      }
      n = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
      out.push_back({n,
                     {kCube[a][0], kCube[a][1], kCube[a][2]},
                     {kCube[b][0], kCube[b][1], kCube[b][2]},
                     {kCube[c][0], kCube[c][1], kCube[c][2]}});
    }
  }
  return out;
}

inline std::string cubeStlAscii() {
  std::string s = "solid cube\n";
  for (const auto& t : cubeTriangles()) {
    s += "  facet normal " + num(t[0][0]) + " " + num(t[0][1]) + " " + num(t[0][2]) + "\n    outer loop\n";
    for (int v = 1; v <= 3; ++v) s += "      vertex " + num(t[v][0]) + " " + num(t[v][1]) + " " + num(t[v][2]) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  s += "endsolid cube\n";
  return s;
}

inline std::string cubeStlBinary() {
  std::string s(80, '\0');
  const char tag[] = "binary STL cube";
  std::memcpy(s.data(), tag, sizeof tag - 1);
  const auto tris = cubeTriangles();
  put<std::uint32_t>(s, static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (const auto& v : t)
      for (double c : v) put<float>(s, static_cast<float>(c));
    put<std::uint16_t>(s, 0);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Point clouds: 24 points on a sphere of 3 cm with their outward normals

inline std::vector<std::array<float, 6>> spherePoints(int n = 24) {
  std::vector<std::array<float, 6>> out;
  const double golden = 2.399963229728653;  // golden angle: a spiral of nearly even points
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z), a = golden * i;
    const double nx = r * std::cos(a), ny = r * std::sin(a);
    out.push_back({static_cast<float>(0.03 * nx), static_cast<float>(0.03 * ny), static_cast<float>(0.03 * z),
                   static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(z)});
  }
  return out;
}

inline std::string pcdHeader(bool normals, std::size_t n, const char* data) {
  std::string s = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  s += normals ? "FIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\n"
               : "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  s += "WIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA " +
       data + "\n";
  return s;
}

inline std::string cloudPcdAscii(bool normals) {
  const auto pts = spherePoints();
  std::string s = pcdHeader(normals, pts.size(), "ascii");
  for (const auto& p : pts) {
    for (int k = 0; k < (normals ? 6 : 3); ++k) {
      if (k > 0) s += ' ';
      s += num(p[static_cast<std::size_t>(k)]);
    }
    s += "\n";
  }
  return s;
}

inline std::string cloudPcdBinary() {
  const auto pts = spherePoints();
  std::string s = pcdHeader(true, pts.size(), "binary");
  for (const auto& p : pts)
    for (float v : p) put<float>(s, v);
  return s;
}

/// binary_compressed: u32 compressed size, u32 raw size, then LZF data of the fields one after
/// the other (all x, all y, ...). The LZF stream here is literal runs only (control byte
/// len - 1 < 32, then len bytes), which every LZF decoder reads.
inline std::string cloudPcdCompressed() {
  const auto pts = spherePoints();
  std::string raw;
  for (int k = 0; k < 6; ++k)
    for (const auto& p : pts) put<float>(raw, p[static_cast<std::size_t>(k)]);
  std::string lzf;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t len = std::min<std::size_t>(32, raw.size() - i);
    lzf.push_back(static_cast<char>(len - 1));
    lzf.append(raw, i, len);
  }
  std::string s = pcdHeader(true, pts.size(), "binary_compressed");
  put<std::uint32_t>(s, static_cast<std::uint32_t>(lzf.size()));
  put<std::uint32_t>(s, static_cast<std::uint32_t>(raw.size()));
  return s + lzf;
}

/// A PLY point cloud (no face element): ASCII with nx/ny/nz, or binary little-endian floats with
/// normal_x/normal_y/normal_z and an extra property.
inline std::string cloudPly(bool binary) {
  const auto pts = spherePoints();
  std::string s = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") + " 1.0\nelement vertex " +
                  std::to_string(pts.size()) +
                  "\nproperty float x\nproperty float y\n"
                  "property float z\n";
  s += binary ? "property float normal_x\nproperty float normal_y\nproperty float normal_z\nproperty uchar alpha\n"
              : "property float nx\nproperty float ny\nproperty float nz\n";
  s += "end_header\n";
  for (const auto& p : pts) {
    if (binary) {
      for (float v : p) put<float>(s, v);
      put<std::uint8_t>(s, 255);
    } else {
      for (int k = 0; k < 6; ++k) {
        if (k > 0) s += ' ';
        s += num(p[static_cast<std::size_t>(k)]);
      }
      s += "\n";
    }
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Contacts: four fingertips around a 3 cm sphere (a force-closure grasp with mu = 0.5)

inline std::string contactsCsv() {
  return "x,y,z,nx,ny,nz\n"
         "0.03,0,0,1,0,0\n"
         "-0.015,0.026,0,-0.5,0.866,0\n"
         "-0.015,-0.026,0,-0.5,-0.866,0\n"
         "0,0,0.03,0,0,1\n";
}

// ---------------------------------------------------------------------------------------------
// Batch manifests (graspmap batch): every per-object option, a comment, a blank line, an absolute
// path, a name of its own

inline std::string batchManifest() {
  return "# objects of one batch\n"
         "box_60mm.obj --sigma 0.03 --orientations 24\n"
         "\n"
         "sub/cylinder.ply --scale 0.001 --mu 0.7 --fingers thumb,index,middle --name cyl_a   # comment\n"
         "/abs/mug.off --name mug_b\n";
}

// ---------------------------------------------------------------------------------------------
// Map files (docs/map-format.md): header of 64 bytes, table of 32-byte entries at 64, sections at
// multiples of 64, zero padding, xxh3-64 checksums of every section, of the table and of the
// header's first 48 bytes.

namespace mapfile {

constexpr std::size_t kHeader = 64, kEntry = 32, kAlign = 64;

template <typename T>
T readAt(const std::string& b, std::size_t pos) {
  T v{};
  if (pos + sizeof(T) <= b.size()) std::memcpy(&v, b.data() + pos, sizeof(T));
  return v;
}

template <typename T>
void writeAt(std::string& b, std::size_t pos, T v) {
  if (pos + sizeof(T) <= b.size()) std::memcpy(b.data() + pos, &v, sizeof(T));
}

inline std::uint64_t xxh3(const std::string& b, std::size_t off, std::size_t len) {
  return std::strtoull(map::xxh3Hex(b.substr(off, len)).c_str(), nullptr, 16);
}

struct Section {
  std::uint32_t id = 0;
  std::string bytes;
};

/// The sections of a valid map file, in table order.
inline std::vector<Section> sections(const std::string& b) {
  std::vector<Section> out;
  const auto count = readAt<std::uint32_t>(b, 24);
  const auto table = readAt<std::uint64_t>(b, 32);
  for (std::uint32_t s = 0; s < count; ++s) {
    const std::size_t e = table + s * kEntry;
    out.push_back(
        {readAt<std::uint32_t>(b, e), b.substr(readAt<std::uint64_t>(b, e + 8), readAt<std::uint64_t>(b, e + 16))});
  }
  return out;
}

/// A map file of `secs` in the writer's layout (table at 64, sections aligned to 64), header
/// fields from `like` (magic, version), every checksum computed.
inline std::string assemble(const std::string& like, const std::vector<Section>& secs) {
  std::size_t offset = kHeader + secs.size() * kEntry;
  std::vector<std::size_t> offs;
  for (const auto& s : secs) {
    offset = (offset + kAlign - 1) / kAlign * kAlign;
    offs.push_back(offset);
    offset += s.bytes.size();
  }
  const std::size_t total = (offset + kAlign - 1) / kAlign * kAlign;
  std::string b(total, '\0');
  std::memcpy(b.data(), like.data(), 16);  // magic, version, header size
  writeAt<std::uint64_t>(b, 16, total);
  writeAt<std::uint32_t>(b, 24, static_cast<std::uint32_t>(secs.size()));
  writeAt<std::uint64_t>(b, 32, kHeader);
  for (std::size_t s = 0; s < secs.size(); ++s) {
    const std::size_t e = kHeader + s * kEntry;
    writeAt<std::uint32_t>(b, e, secs[s].id);
    writeAt<std::uint64_t>(b, e + 8, offs[s]);
    writeAt<std::uint64_t>(b, e + 16, secs[s].bytes.size());
    if (!secs[s].bytes.empty()) std::memcpy(b.data() + offs[s], secs[s].bytes.data(), secs[s].bytes.size());
    writeAt<std::uint64_t>(b, e + 24, xxh3(b, offs[s], secs[s].bytes.size()));
  }
  writeAt<std::uint64_t>(b, 40, xxh3(b, kHeader, secs.size() * kEntry));
  writeAt<std::uint64_t>(b, 48, xxh3(b, 0, 48));
  return b;
}

/// Recomputes what can be recomputed after an edit of the header or the table: each section
/// checksum whose entry is in range, the table checksum when the table is, the header checksum.
inline void rehashWhatFits(std::string& b) {
  const auto count = readAt<std::uint32_t>(b, 24);
  const auto table = readAt<std::uint64_t>(b, 32);
  if (count <= 64 && table <= b.size() && count * kEntry <= b.size() - table) {
    for (std::uint32_t s = 0; s < count; ++s) {
      const std::size_t e = table + s * kEntry;
      const auto off = readAt<std::uint64_t>(b, e + 8), len = readAt<std::uint64_t>(b, e + 16);
      if (off <= b.size() && len <= b.size() - off) writeAt<std::uint64_t>(b, e + 24, xxh3(b, off, len));
    }
    writeAt<std::uint64_t>(b, 40, xxh3(b, table, count * kEntry));
  }
  writeAt<std::uint64_t>(b, 48, xxh3(b, 0, 48));
}

/// Map mutants in three kinds (by index mod 3): raw byte mutations (the checksums then refuse
/// almost all of them); one section's bytes mutated and the file rebuilt with every checksum
/// recomputed (the decoder's bounds and the content checks see them); a header or table field set
/// to a boundary value with the checksums recomputed (offsets and lengths near 2^64, counts).
inline Mutant mutateMap(const std::string& seed_input, std::uint64_t seed, std::uint64_t index) {
  const Mutator generic(std::size_t{8} << 20);
  const int kind = static_cast<int>(index % 3);
  if (kind == 0) {
    Mutant m = generic.mutate(seed_input, seed, index);
    m.how = "raw: " + m.how;
    return m;
  }
  SplitMix64 rng(seed ^ (0xD1B54A32D192ED03ull * (index + 1)));
  if (kind == 1) {
    std::vector<Section> secs = sections(seed_input);
    const std::size_t s = static_cast<std::size_t>(rng.next() % secs.size());
    const int rounds = 1 + static_cast<int>(rng.next() % 3);
    std::string how =
        "section id " + std::to_string(secs[s].id) + " (" + std::to_string(secs[s].bytes.size()) + " bytes) rehashed:";
    for (int r = 0; r < rounds; ++r) how += " " + generic.once(secs[s].bytes, rng) + ";";
    return {assemble(seed_input, secs), how};
  }
  std::string b = seed_input;
  const auto count = readAt<std::uint32_t>(b, 24);
  struct Field {
    std::size_t at, width;
    const char* name;
  };
  std::vector<Field> fields{{8, 4, "version"},        {12, 4, "header size"}, {16, 8, "file size"},
                            {24, 4, "section count"}, {28, 4, "reserved"},    {32, 8, "table offset"},
                            {56, 8, "reserved tail"}};
  for (std::uint32_t s = 0; s < count; ++s) {
    const std::size_t e = kHeader + s * kEntry;
    fields.push_back({e, 4, "entry id"});
    fields.push_back({e + 4, 4, "entry reserved"});
    fields.push_back({e + 8, 8, "entry offset"});
    fields.push_back({e + 16, 8, "entry length"});
  }
  const Field f = fields[static_cast<std::size_t>(rng.next() % fields.size())];
  const std::uint64_t old = f.width == 4 ? readAt<std::uint32_t>(b, f.at) : readAt<std::uint64_t>(b, f.at);
  std::uint64_t v = 0;
  switch (rng.next() % 4) {
    case 0:
      v = interestingWords()[static_cast<std::size_t>(rng.next() % interestingWords().size())];
      break;
    case 1:
      v = old + 1 + rng.next() % 128;
      break;
    case 2:
      v = old - 1 - rng.next() % 128;
      break;
    default:
      v = old ^ (std::uint64_t{1} << (rng.next() % (8 * f.width)));
  }
  if (f.width == 4)
    writeAt<std::uint32_t>(b, f.at, static_cast<std::uint32_t>(v));
  else
    writeAt<std::uint64_t>(b, f.at, v);
  rehashWhatFits(b);
  return {b, std::string("table: ") + f.name + " at byte " + std::to_string(f.at) + ": " + std::to_string(old) +
                 " -> " + std::to_string(f.width == 4 ? static_cast<std::uint32_t>(v) : v) + ", checksums recomputed"};
}

}  // namespace mapfile

}  // namespace graspmap::fuzz
