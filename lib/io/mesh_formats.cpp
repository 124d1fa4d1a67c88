#include "mesh_formats.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>

#include "graspmap/core/error.hpp"

namespace graspmap::io::detail {

namespace {

using Face = std::array<std::uint32_t, 3>;

std::string str(std::size_t v) {
  return std::to_string(v);
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

/// Splits `line` into whitespace-separated tokens (views into the line).
void tokens(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
}

/// A whole token as a number, or nothing (no partial parses: "0.3x" is not a number).
bool toDouble(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

bool toInt(std::string_view t, long long& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return false;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

/// Iterates over the lines of a text file, '#' comments removed; counts lines for messages.
class LineReader {
 public:
  /// A UTF-8 byte order mark before the first line (editors on Windows write one) is skipped: left
  /// in, it glues onto the first keyword and that line ("v ...") would be ignored.
  explicit LineReader(std::string_view text) : text_(text) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }
  /// Next line that is not blank after removing its comment; false at the end.
  bool next(std::string_view& line, std::vector<std::string_view>& toks) {
    while (pos_ < text_.size()) {
      std::size_t e = text_.find('\n', pos_);
      if (e == std::string_view::npos) e = text_.size();
      std::string_view l = text_.substr(pos_, e - pos_);
      pos_ = e + 1;
      ++line_no_;
      const std::size_t hash = l.find('#');
      if (hash != std::string_view::npos) l = l.substr(0, hash);
      tokens(l, toks);
      if (!toks.empty()) {
        line = l;
        return true;
      }
    }
    return false;
  }
  [[nodiscard]] std::size_t lineNumber() const { return line_no_; }
  /// Lines left (an upper bound on the records that can still follow).
  [[nodiscard]] std::size_t linesLeft() const {
    if (pos_ >= text_.size()) return 0;
    return static_cast<std::size_t>(std::count(text_.begin() + static_cast<std::ptrdiff_t>(pos_), text_.end(), '\n')) +
           1;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
};

void checkIndex(long long idx, std::size_t nv, const std::string& where) {
  if (idx < 0 || static_cast<unsigned long long>(idx) >= nv) {
    throw InputError(where + ": vertex index " + std::to_string(idx) + " out of range (" + str(nv) + " vertices)");
  }
}

/// Polygons up to this many vertices are fanned from their first vertex; larger ones are cut as a
/// strip (addPolygon).
constexpr std::size_t kMaxFanVertices = 32;

/// Triangulation of a (convex, planar) polygon of `n` indices, bounded by the face limit; the
/// triangles keep the polygon's winding. Small polygons: the fan from the first vertex. Large ones
/// (a cylinder's 8,000-gon cap): a zigzag strip between the two ends of the index list, whose
/// triangles each meet only their neighbours. A fan's triangles all meet at its first vertex, so
/// every pair of their boxes overlaps and the mesh's self-intersection test took quadratic time
/// (17.5 s for one 8,000-gon).
void addPolygon(const std::vector<std::uint32_t>& poly, std::vector<Face>& faces, const LoadLimits& limits,
                const std::string& source) {
  const auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (faces.size() >= limits.max_faces) {
      throw InputError(source + ": more than " + str(limits.max_faces) + " triangles (the face limit)");
    }
    faces.push_back({a, b, c});
  };
  if (poly.size() <= kMaxFanVertices) {
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) add(poly[0], poly[i], poly[i + 1]);
    return;
  }
  std::size_t lo = 0, hi = poly.size() - 1;
  for (bool front = true; hi - lo >= 2; front = !front) {
    if (front) {
      add(poly[lo], poly[lo + 1], poly[hi]);
      ++lo;
    } else {
      add(poly[lo], poly[hi - 1], poly[hi]);
      --hi;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool plyType(std::string_view name, PlyType& t) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [n, v] : kNames)
    if (name == n) {
      t = v;
      return true;
    }
  return false;
}

std::size_t plySize(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

bool plyIsInteger(PlyType t) {
  return t != PlyType::Float32 && t != PlyType::Float64;
}

/// An ASCII integer must fit the property's declared type (as the binary encoding would).
bool fitsType(PlyType t, long long v) {
  switch (t) {
    case PlyType::Int8: return v >= -128 && v <= 127;
    case PlyType::UInt8: return v >= 0 && v <= 255;
    case PlyType::Int16: return v >= -32768 && v <= 32767;
    case PlyType::UInt16: return v >= 0 && v <= 65535;
    case PlyType::Int32: return v >= -2147483648LL && v <= 2147483647LL;
    case PlyType::UInt32: return v >= 0 && v <= 4294967295LL;
    default: return true;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;
  bool list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_begin = 0;
};

constexpr std::size_t kMaxHeaderBytes = 1u << 20;
constexpr std::size_t kMaxHeaderLines = 10000;

PlyHeader parsePlyHeader(const std::string& bytes, const std::string& source) {
  const auto fail = [&](std::size_t line, const std::string& what) -> void {
    throw InputError(source + ": PLY header line " + str(line) + ": " + what);
  };
  if (bytes.compare(0, 3, "ply") != 0 || bytes.size() < 4 || (bytes[3] != '\n' && bytes[3] != '\r')) {
    throw InputError(source + ": not a PLY file (missing 'ply' magic)");
  }
  PlyHeader h;
  bool have_format = false;
  std::size_t pos = 0, line_no = 0;
  std::vector<std::string_view> toks;
  const std::string_view all(bytes);
  while (true) {
    if (pos >= bytes.size() || pos > kMaxHeaderBytes || line_no >= kMaxHeaderLines) {
      throw InputError(source + ": PLY header has no end_header");
    }
    std::size_t e = all.find('\n', pos);
    if (e == std::string_view::npos) throw InputError(source + ": PLY header has no end_header");
    std::string_view line = all.substr(pos, e - pos);
    pos = e + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    tokens(line, toks);
    if (line_no == 1) continue;  // "ply"
    if (toks.empty()) continue;
    const std::string_view key = toks[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      if (!have_format) fail(line_no, "no format line before end_header");
      h.data_begin = pos;
      return h;
    }
    if (key == "format") {
      if (toks.size() != 3) fail(line_no, "format needs a type and a version");
      if (toks[1] == "ascii") {
        h.format = PlyFormat::Ascii;
      } else if (toks[1] == "binary_little_endian") {
        h.format = PlyFormat::BinaryLittle;
      } else if (toks[1] == "binary_big_endian") {
        h.format = PlyFormat::BinaryBig;
      } else {
        fail(line_no, "unknown format '" + std::string(toks[1]) + "'");
      }
      if (toks[2] != "1.0" && toks[2] != "1") fail(line_no, "unsupported version " + std::string(toks[2]));
      have_format = true;
      continue;
    }
    if (key == "element") {
      long long n = 0;
      if (toks.size() != 3 || !toInt(toks[2], n) || n < 0) fail(line_no, "element needs a name and a count >= 0");
      h.elements.push_back({std::string(toks[1]), static_cast<std::uint64_t>(n), {}});
      continue;
    }
    if (key == "property") {
      if (h.elements.empty()) fail(line_no, "property before any element");
      PlyProperty p;
      if (toks.size() == 5 && toks[1] == "list") {
        p.list = true;
        if (!plyType(toks[2], p.count_type) || !plyIsInteger(p.count_type))
          fail(line_no, "bad list count type '" + std::string(toks[2]) + "'");
        if (!plyType(toks[3], p.type)) fail(line_no, "unknown type '" + std::string(toks[3]) + "'");
        p.name = std::string(toks[4]);
      } else if (toks.size() == 3) {
        if (!plyType(toks[1], p.type)) fail(line_no, "unknown type '" + std::string(toks[1]) + "'");
        p.name = std::string(toks[2]);
      } else {
        fail(line_no, "malformed property");
      }
      h.elements.back().props.push_back(std::move(p));
      continue;
    }
    fail(line_no, "unknown keyword '" + std::string(key) + "'");
  }
}

/// Reads the data section value by value, in ASCII or binary, never past the end.
class PlyData {
 public:
  PlyData(const std::string& bytes, const PlyHeader& h, const std::string& source)
      : p_(bytes.data() + h.data_begin), end_(bytes.data() + bytes.size()), format_(h.format), source_(source) {}

  [[nodiscard]] std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

  double value(PlyType t, const char* what) {
    return format_ == PlyFormat::Ascii ? asciiValue(t, what) : binaryValue(t, what);
  }

  /// After the last element: only whitespace may follow ASCII data.
  void finish() {
    if (format_ != PlyFormat::Ascii) return;
    while (p_ < end_ && isSpace(*p_)) ++p_;
    if (p_ < end_) throw InputError(source_ + ": PLY has data after its last declared element");
  }

 private:
  double asciiValue(PlyType t, const char* what) {
    while (p_ < end_ && isSpace(*p_)) ++p_;
    const char* b = p_;
    while (p_ < end_ && !isSpace(*p_)) ++p_;
    if (p_ == b) throw InputError(source_ + ": PLY truncated: the data ends inside the " + what + " element");
    const std::string_view tok(b, static_cast<std::size_t>(p_ - b));
    if (plyIsInteger(t)) {
      long long v = 0;
      if (!toInt(tok, v))
        throw InputError(source_ + ": PLY " + what + ": '" + std::string(tok.substr(0, 40)) + "' is not an integer");
      if (!fitsType(t, v)) {
        throw InputError(source_ + ": PLY " + what + ": " + std::string(tok.substr(0, 40)) +
                         " is out of range for its declared type");
      }
      return static_cast<double>(v);
    }
    double v = 0.0;
    if (!toDouble(tok, v))
      throw InputError(source_ + ": PLY " + what + ": '" + std::string(tok.substr(0, 40)) + "' is not a number");
    // A float property holds a float: the decimal text is read as the float it stands for.
    return t == PlyType::Float32 ? static_cast<double>(static_cast<float>(v)) : v;
  }

  double binaryValue(PlyType t, const char* what) {
    const std::size_t n = plySize(t);
    if (left() < n) throw InputError(source_ + ": PLY truncated: the data ends inside the " + what + " element");
    unsigned char b[8];
    std::memcpy(b, p_, n);
    p_ += n;
    if (format_ == PlyFormat::BinaryBig) std::reverse(b, b + n);  // x86 and ARM hosts are little-endian
    switch (t) {
      case PlyType::Int8:
        return static_cast<double>(static_cast<std::int8_t>(b[0]));
      case PlyType::UInt8:
        return static_cast<double>(b[0]);
      case PlyType::Int16:
        return static_cast<double>(load<std::int16_t>(b));
      case PlyType::UInt16:
        return static_cast<double>(load<std::uint16_t>(b));
      case PlyType::Int32:
        return static_cast<double>(load<std::int32_t>(b));
      case PlyType::UInt32:
        return static_cast<double>(load<std::uint32_t>(b));
      case PlyType::Float32:
        return static_cast<double>(load<float>(b));
      case PlyType::Float64:
        return load<double>(b);
    }
    return 0.0;
  }

  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return v;
  }

  const char* p_;
  const char* end_;
  PlyFormat format_;
  const std::string& source_;
};

/// Smallest number of bytes one record of `e` can take: binary sizes, or one character and a
/// separator per ASCII value.
std::size_t minRecordBytes(const PlyElement& e, PlyFormat f) {
  std::size_t n = 0;
  for (const auto& p : e.props) n += f == PlyFormat::Ascii ? 2 : plySize(p.list ? p.count_type : p.type);
  return n;
}

int findProperty(const PlyElement& e, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (std::size_t i = 0; i < e.props.size(); ++i)
      if (!e.props[i].list && e.props[i].name == n) return static_cast<int>(i);
  return -1;
}

}  // namespace

std::size_t plyDeclaredFaces(const std::string& bytes, const std::string& source) {
  const PlyHeader h = parsePlyHeader(bytes, source);
  for (const auto& e : h.elements)
    if (e.name == "face") return static_cast<std::size_t>(e.count);
  return 0;
}

PlyContent parsePly(const std::string& bytes, const std::string& source, const LoadLimits& limits) {
  const PlyHeader h = parsePlyHeader(bytes, source);
  PlyData data(bytes, h, source);
  PlyContent out;
  bool have_vertex = false;
  std::vector<std::uint32_t> poly;
  std::vector<std::int64_t> raw_indices;  // face indices, checked once the vertex count is known
  std::vector<std::uint32_t> face_sizes;
  for (const PlyElement& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    const std::size_t limit = is_vertex ? limits.max_vertices : limits.max_faces;
    if (e.count > limit) {
      throw InputError(source + ": PLY declares " + std::to_string(e.count) + " " + e.name + " elements (limit " +
                       str(limit) + ")");
    }
    const std::size_t min_bytes = minRecordBytes(e, h.format);
    if (min_bytes == 0 && e.count > 0) throw InputError(source + ": PLY element '" + e.name + "' has no properties");
    if (e.count > 0 && e.count > data.left() / min_bytes) {
      throw InputError(source + ": PLY declares " + std::to_string(e.count) + " " + e.name + " elements but only " +
                       str(data.left()) + " bytes of data follow (truncated or corrupt)");
    }
    const std::size_t n = static_cast<std::size_t>(e.count);
    int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, ilist = -1;
    if (is_vertex) {
      if (have_vertex) throw InputError(source + ": PLY has two vertex elements");
      have_vertex = true;
      ix = findProperty(e, {"x"});
      iy = findProperty(e, {"y"});
      iz = findProperty(e, {"z"});
      if (ix < 0 || iy < 0 || iz < 0) throw InputError(source + ": PLY vertex element has no x, y, z properties");
      inx = findProperty(e, {"nx", "normal_x"});
      iny = findProperty(e, {"ny", "normal_y"});
      inz = findProperty(e, {"nz", "normal_z"});
      if ((inx >= 0) != (iny >= 0) || (iny >= 0) != (inz >= 0))
        throw InputError(source + ": PLY vertex normals are incomplete");
      out.vertices.reserve(n);
      if (inx >= 0) out.normals.reserve(n);
    }
    if (is_face) {
      if (out.declared_faces > 0) throw InputError(source + ": PLY has two face elements");
      out.declared_faces = n;
      for (std::size_t i = 0; i < e.props.size() && ilist < 0; ++i)
        if (e.props[i].list && (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index"))
          ilist = static_cast<int>(i);
      if (n > 0 && ilist < 0) throw InputError(source + ": PLY face element has no vertex_indices list");
      if (ilist >= 0 && !plyIsInteger(e.props[static_cast<std::size_t>(ilist)].type)) {
        throw InputError(source + ": PLY vertex_indices are not integers");
      }
      face_sizes.reserve(n);
      raw_indices.reserve(std::min<std::size_t>(n * 3, limits.max_faces));
    }
    const char* what = is_vertex ? "vertex" : (is_face ? "face" : "other");
    double vals[6] = {0, 0, 0, 0, 0, 0};
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        const int ipi = static_cast<int>(pi);
        if (p.list) {
          const double c = data.value(p.count_type, what);
          if (c < 0) throw InputError(source + ": PLY " + what + " " + str(r) + " has a negative list length");
          const auto count = static_cast<std::size_t>(c);
          if (count > data.left() / (h.format == PlyFormat::Ascii ? 2 : plySize(p.type)) + 1) {
            throw InputError(source + ": PLY truncated: " + what + " " + str(r) + " declares a list of " + str(count) +
                             " values");
          }
          if (is_face && ipi == ilist) {
            if (count < 3)
              throw InputError(source + ": PLY face " + str(r) + " has " + str(count) +
                               " vertex indices (3 or more needed)");
            if (raw_indices.size() + count > 3 * limits.max_faces)
              throw InputError(source + ": PLY faces exceed the face limit");
            face_sizes.push_back(static_cast<std::uint32_t>(count));
            for (std::size_t k = 0; k < count; ++k) {
              // Clamped in double before the conversion (a huge index would not fit int64); any
              // index this large is out of range and refused by name below.
              const double idx = std::clamp(data.value(p.type, what), -9.0e18, 9.0e18);
              raw_indices.push_back(static_cast<std::int64_t>(idx));
            }
          } else {
            for (std::size_t k = 0; k < count; ++k) (void)data.value(p.type, what);
          }
          continue;
        }
        const double v = data.value(p.type, what);
        if (!is_vertex) continue;
        if (ipi == ix) vals[0] = v;
        if (ipi == iy) vals[1] = v;
        if (ipi == iz) vals[2] = v;
        if (ipi == inx) vals[3] = v;
        if (ipi == iny) vals[4] = v;
        if (ipi == inz) vals[5] = v;
      }
      if (is_vertex) {
        out.vertices.emplace_back(vals[0], vals[1], vals[2]);
        if (inx >= 0) out.normals.emplace_back(vals[3], vals[4], vals[5]);
      }
    }
  }
  data.finish();
  if (!have_vertex) throw InputError(source + ": PLY has no vertex element");
  const std::size_t nv = out.vertices.size();
  std::size_t at = 0;
  for (std::size_t f = 0; f < face_sizes.size(); ++f) {
    poly.clear();
    for (std::uint32_t k = 0; k < face_sizes[f]; ++k) {
      const std::int64_t idx = raw_indices[at++];
      checkIndex(idx, nv, source + ": PLY face " + str(f));
      poly.push_back(static_cast<std::uint32_t>(idx));
    }
    addPolygon(poly, out.faces, limits, source);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// OFF

object::TriangleMesh parseOff(const std::string& bytes, const std::string& source, const LoadLimits& limits) {
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> toks;
  const auto at = [&] { return source + ": OFF line " + str(lines.lineNumber()); };
  if (!lines.next(line, toks)) throw InputError(source + ": not an OFF file (no header)");
  // [ST][C][N]OFF; the 4-D and n-D variants ('4', 'n') and binary OFF are refused.
  std::string_view key = toks[0];
  const std::string kw(key);
  const bool ok_kw = kw.size() >= 3 && kw.compare(kw.size() - 3, 3, "OFF") == 0 && [&] {
    std::string_view pre = key.substr(0, key.size() - 3);
    if (pre.substr(0, 2) == "ST") pre.remove_prefix(2);
    if (!pre.empty() && pre.front() == 'C') pre.remove_prefix(1);
    if (!pre.empty() && pre.front() == 'N') pre.remove_prefix(1);
    return pre.empty();
  }();
  if (!ok_kw) {
    if (kw.find("4OFF") != std::string::npos || kw.find("nOFF") != std::string::npos) {
      throw InputError(source + ": " + kw + " (a 4-D or n-D OFF file) is not supported; 3-D OFF only");
    }
    throw InputError(source + ": not an OFF file (missing 'OFF' header, found '" + kw.substr(0, 40) + "')");
  }
  std::size_t first = 1;
  if (toks.size() > 1 && toks[1] == "BINARY")
    throw InputError(source + ": binary OFF is not supported (ASCII OFF only)");
  if (toks.size() == first) {
    if (!lines.next(line, toks)) throw InputError(source + ": OFF has no vertex and face counts");
    first = 0;
  }
  long long nv = 0, nf = 0;
  if (toks.size() < first + 2 || !toInt(toks[first], nv) || !toInt(toks[first + 1], nf) || nv < 0 || nf < 0) {
    throw InputError(at() + ": expected the vertex, face (and edge) counts");
  }
  if (static_cast<unsigned long long>(nv) > limits.max_vertices ||
      static_cast<unsigned long long>(nf) > limits.max_faces) {
    throw InputError(source + ": OFF declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                     " faces (limits " + str(limits.max_vertices) + ", " + str(limits.max_faces) + ")");
  }
  const std::size_t left = lines.linesLeft();
  if (static_cast<std::size_t>(nv) + static_cast<std::size_t>(nf) > left) {
    throw InputError(source + ": OFF declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                     " faces but only " + str(left) + " lines follow (truncated or corrupt)");
  }
  object::TriangleMesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(nv));
  for (long long i = 0; i < nv; ++i) {
    if (!lines.next(line, toks))
      throw InputError(source + ": OFF truncated: " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    double x = 0, y = 0, z = 0;
    if (toks.size() < 3 || !toDouble(toks[0], x) || !toDouble(toks[1], y) || !toDouble(toks[2], z)) {
      throw InputError(at() + ": vertex " + std::to_string(i) + " needs three numbers");
    }
    mesh.vertices.emplace_back(x, y, z);
  }
  std::vector<std::uint32_t> poly;
  mesh.faces.reserve(static_cast<std::size_t>(nf));
  for (long long f = 0; f < nf; ++f) {
    if (!lines.next(line, toks))
      throw InputError(source + ": OFF truncated: " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    long long n = 0;
    if (!toInt(toks[0], n) || n < 3 || static_cast<std::size_t>(n) > toks.size() - 1) {
      throw InputError(at() + ": face " + std::to_string(f) + " needs a vertex count >= 3 and that many indices");
    }
    poly.clear();
    for (long long k = 1; k <= n; ++k) {
      long long idx = 0;
      if (!toInt(toks[static_cast<std::size_t>(k)], idx))
        throw InputError(at() + ": face " + std::to_string(f) + ": index is not an integer");
      checkIndex(idx, mesh.vertices.size(), at() + ": face " + std::to_string(f));
      poly.push_back(static_cast<std::uint32_t>(idx));
    }
    // What follows the indices on the line is the face's colour: ignored.
    addPolygon(poly, mesh.faces, limits, source);
  }
  if (lines.next(line, toks)) throw InputError(at() + ": data after the declared " + std::to_string(nf) + " faces");
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// OBJ

object::TriangleMesh parseObj(const std::string& bytes, const std::string& source, const LoadLimits& limits) {
  LineReader lines(bytes);
  std::string_view line;
  std::vector<std::string_view> toks;
  object::TriangleMesh mesh;
  std::vector<long long> raw;  // face corners as written (1-based or negative), resolved below
  std::vector<std::uint32_t> sizes;
  const auto at = [&] { return source + ": OBJ line " + str(lines.lineNumber()); };
  while (lines.next(line, toks)) {
    const std::string_view key = toks[0];
    if (key == "v") {
      double x = 0, y = 0, z = 0;
      if (toks.size() < 4 || !toDouble(toks[1], x) || !toDouble(toks[2], y) || !toDouble(toks[3], z)) {
        throw InputError(at() + ": a vertex needs three numbers");
      }
      if (mesh.vertices.size() >= limits.max_vertices)
        throw InputError(source + ": more than " + str(limits.max_vertices) + " vertices (the limit)");
      mesh.vertices.emplace_back(x, y, z);
    } else if (key == "f") {
      if (toks.size() < 4) throw InputError(at() + ": a face needs 3 or more vertices");
      for (std::size_t k = 1; k < toks.size(); ++k) {
        // v, v/vt, v/vt/vn or v//vn: the position index is the first field.
        const std::string_view t = toks[k].substr(0, toks[k].find('/'));
        long long idx = 0;
        if (!toInt(t, idx) || idx == 0)
          throw InputError(at() + ": '" + std::string(toks[k].substr(0, 40)) + "' is not a vertex index");
        // A negative index counts back from the vertices defined so far.
        if (idx < 0) {
          idx += static_cast<long long>(mesh.vertices.size());
          if (idx < 0)
            throw InputError(at() + ": relative vertex index " + std::string(t) + " before the first vertex");
        } else {
          idx -= 1;
        }
        raw.push_back(idx);
      }
      sizes.push_back(static_cast<std::uint32_t>(toks.size() - 1));
      if (raw.size() > 3 * limits.max_faces) throw InputError(source + ": faces exceed the face limit");
    }
    // Every other statement (vt, vn, g, o, s, usemtl, mtllib, l, p, ...) does not change the
    // surface and is skipped.
  }
  std::vector<std::uint32_t> poly;
  std::size_t at_i = 0;
  for (std::size_t f = 0; f < sizes.size(); ++f) {
    poly.clear();
    for (std::uint32_t k = 0; k < sizes[f]; ++k) {
      const long long idx = raw[at_i++];
      if (idx >= static_cast<long long>(mesh.vertices.size())) {
        throw InputError(source + ": OBJ face " + str(f) + ": vertex index " + std::to_string(idx + 1) +
                         " out of range (" + str(mesh.vertices.size()) + " vertices)");
      }
      poly.push_back(static_cast<std::uint32_t>(idx));
    }
    addPolygon(poly, mesh.faces, limits, source);
  }
  return mesh;
}

}  // namespace graspmap::io::detail
