#include "graspmap/map/map_file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string_view>

#include "graspmap/core/bytes.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/map/nearest.hpp"
#include "map_decode.hpp"

namespace graspmap::map {

static_assert(std::endian::native == std::endian::little, "the map format is little-endian; add byte swapping");

namespace {

constexpr char kMagic[8] = {'G', 'R', 'A', 'S', 'P', 'M', 'A', 'P'};
constexpr std::size_t kHeaderSize = 64;
constexpr std::size_t kEntrySize = 32;
constexpr std::size_t kAlign = 64;

enum SectionId : std::uint32_t {
  kGrid = 1,
  kObject = 2,
  kVoxels = 3,
  kPoses = 4,
  kNearest = 5,
  kProvenance = 6,
  kFingers = 7,
  kHand = 8,
  kRegions = 9
};

const char* sectionName(std::uint32_t id) {
  switch (id) {
    case kGrid: return "GRID";
    case kObject: return "OBJECT";
    case kVoxels: return "VOXELS";
    case kPoses: return "POSES";
    case kNearest: return "NEAREST";
    case kProvenance: return "PROVENANCE";
    case kFingers: return "FINGERS";
    case kHand: return "HAND";
    case kRegions:
      return "REGIONS";
  }
  return "UNKNOWN";
}

void putVec(ByteWriter& w, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) w.put<double>(v[k]);
}
void putVecf(ByteWriter& w, const Eigen::Vector3f& v) {
  for (int k = 0; k < 3; ++k) w.put<float>(v[k]);
}
Eigen::Vector3d getVec(ByteReader& r) {
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = r.get<double>();
  return v;
}
Eigen::Vector3f getVecf(ByteReader& r) {
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) v[k] = r.get<float>();
  return v;
}

std::size_t poseRecordSize(std::size_t fingers, std::size_t dofs) {
  return 4 * (4 + 3 + 1) + fingers * 12 + dofs * 4;
}

}  // namespace

std::string serializeMap(const GraspMap& m) {
  m.validate("map");
  std::vector<std::pair<std::uint32_t, std::string>> sections;
  {
    ByteWriter w;
    putVec(w, m.origin);
    w.put<double>(m.sigma);
    w.put<std::int32_t>(m.dims.nx);
    w.put<std::int32_t>(m.dims.ny);
    w.put<std::int32_t>(m.dims.nz);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(m.fingers.size()));
    w.put<std::uint32_t>(m.totalDofs());
    w.put<std::uint32_t>(static_cast<std::uint32_t>(poseRecordSize(m.fingers.size(), m.totalDofs())));
    w.put<std::uint64_t>(m.dims.size());
    w.put<std::uint64_t>(m.validVoxels());
    w.put<std::uint64_t>(m.poses.size());
    w.put<double>(m.zone_inscribed);
    w.put<double>(m.zone_circumscribed);
    sections.emplace_back(kGrid, std::move(w.buf));
  }
  {
    ByteWriter w;
    for (std::size_t f = 0; f < m.fingers.size(); ++f) {
      w.put<std::uint32_t>(m.finger_dofs[f]);
      w.put<std::uint32_t>(static_cast<std::uint32_t>(m.fingers[f].size()));
      w.buf += m.fingers[f];
    }
    sections.emplace_back(kFingers, std::move(w.buf));
  }
  {
    ByteWriter w;
    const auto& o = m.object;
    putVec(w, o.center_of_mass);
    putVec(w, o.gravity);
    w.put<double>(o.cylinder_radius);
    w.put<double>(o.cylinder_h_top);
    w.put<double>(o.cylinder_h_bottom);
    putVec(w, o.bbox_min);
    putVec(w, o.bbox_max);
    w.put<double>(o.torque_scale);
    w.put<std::uint64_t>(o.sample_points.size());
    for (std::size_t i = 0; i < o.sample_points.size(); ++i) {
      putVecf(w, o.sample_points[i]);
      putVecf(w, o.sample_normals[i]);
    }
    sections.emplace_back(kObject, std::move(w.buf));
  }
  {
    ByteWriter w;
    w.buf.reserve(m.dims.size() * 8);
    for (std::size_t v = 0; v < m.dims.size(); ++v) {
      w.put<std::uint32_t>(m.voxel_first[v]);
      w.put<std::uint32_t>(m.voxel_count[v]);
    }
    sections.emplace_back(kVoxels, std::move(w.buf));
  }
  {
    ByteWriter w;
    w.buf.reserve(m.poses.size() * poseRecordSize(m.fingers.size(), m.totalDofs()));
    for (const auto& p : m.poses) {
      w.put<float>(p.orientation.w());
      w.put<float>(p.orientation.x());
      w.put<float>(p.orientation.y());
      w.put<float>(p.orientation.z());
      putVecf(w, p.position);
      w.put<float>(p.epsilon);
      for (auto s : p.ricr_samples) w.put<std::uint32_t>(s);
      for (auto a : p.ricr_area) w.put<float>(a);
      for (auto q : p.q_goal) w.put<float>(q);
      for (auto c : p.contacts) w.put<std::uint32_t>(c);
    }
    sections.emplace_back(kPoses, std::move(w.buf));
  }
  {
    ByteWriter w;
    putVec(w, m.hand.tcp);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(m.hand.proxy_spheres.size()));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(m.hand.name.size()));
    w.buf += m.hand.name;
    for (const auto& sp : m.hand.proxy_spheres)
      for (int k = 0; k < 4; ++k) w.put<float>(sp[k]);
    sections.emplace_back(kHand, std::move(w.buf));
  }
  {
    ByteWriter w;
    for (std::size_t v = 0; v < m.dims.size(); ++v) {
      w.put<std::int32_t>(m.nearest[v]);
      w.put<float>(m.nearest_distance[v]);
    }
    sections.emplace_back(kNearest, std::move(w.buf));
  }
  {
    std::string text;
    for (const auto& [k, v] : m.provenance) {
      if (k.find_first_of("=\n") != std::string::npos || v.find('\n') != std::string::npos) {
        throw InputError("map: provenance key '" + k + "' or its value contains '=' or a newline");
      }
      text += k + "=" + v + "\n";
    }
    sections.emplace_back(kProvenance, std::move(text));
  }
  {
    ByteWriter w;
    const auto& o = m.object;
    w.put<std::uint64_t>(o.region_points.size());
    for (std::size_t i = 0; i < o.region_points.size(); ++i) {
      putVecf(w, o.region_points[i]);
      putVecf(w, o.region_normals[i]);
    }
    std::uint64_t total = 0;
    for (const auto& p : m.poses) total += p.region.size();
    w.put<std::uint64_t>(total);
    for (const auto& p : m.poses)
      for (const auto s : p.region) w.put<std::uint32_t>(s);
    sections.emplace_back(kRegions, std::move(w.buf));
  }
  // Layout: header, table, then sections at 64-byte boundaries.
  const std::size_t table = kHeaderSize;
  std::size_t offset = table + sections.size() * kEntrySize;
  std::vector<std::size_t> offsets;
  for (const auto& [id, bytes] : sections) {
    offset = (offset + kAlign - 1) / kAlign * kAlign;
    offsets.push_back(offset);
    offset += bytes.size();
  }
  const std::size_t total = (offset + kAlign - 1) / kAlign * kAlign;
  std::string out(total, '\0');
  ByteWriter tw;
  for (std::size_t s = 0; s < sections.size(); ++s) {
    tw.put<std::uint32_t>(sections[s].first);
    tw.put<std::uint32_t>(0);
    tw.put<std::uint64_t>(offsets[s]);
    tw.put<std::uint64_t>(sections[s].second.size());
    tw.put<std::uint64_t>(XXH3_64bits(sections[s].second.data(), sections[s].second.size()));
    std::memcpy(out.data() + offsets[s], sections[s].second.data(), sections[s].second.size());
  }
  std::memcpy(out.data() + table, tw.buf.data(), tw.buf.size());
  ByteWriter hw;
  hw.buf.append(kMagic, 8);
  hw.put<std::uint32_t>(kFormatVersion);
  hw.put<std::uint32_t>(kHeaderSize);
  hw.put<std::uint64_t>(total);
  hw.put<std::uint32_t>(static_cast<std::uint32_t>(sections.size()));
  hw.put<std::uint32_t>(0);
  hw.put<std::uint64_t>(table);
  hw.put<std::uint64_t>(XXH3_64bits(tw.buf.data(), tw.buf.size()));
  hw.put<std::uint64_t>(XXH3_64bits(hw.buf.data(), hw.buf.size()));  // bytes [0, 48)
  std::memcpy(out.data(), hw.buf.data(), hw.buf.size());
  return out;
}

namespace {

/// The spans of the sections, each checked against its table entry.
using Sections = std::map<std::uint32_t, std::pair<const char*, std::size_t>>;

/// The frame of a map file: header, section table and zero padding, all checksummed and checked
/// before any section is read; every section the format needs is present.
Sections readFrame(const char* data, std::size_t size, const std::string& src) {
  if (size < kHeaderSize) {
    throw InputError(src + ": truncated: " + std::to_string(size) + " bytes, smaller than the 64-byte header");
  }
  if (std::memcmp(data, kMagic, 8) != 0) throw InputError(src + ": not a graspmap file (bad magic)");
  ByteReader h(data + 8, kHeaderSize - 8, src + ": header");
  const auto version = h.get<std::uint32_t>();
  const auto header_size = h.get<std::uint32_t>();
  const auto file_size = h.get<std::uint64_t>();
  const auto count = h.get<std::uint32_t>();
  const auto header_reserved = h.get<std::uint32_t>();
  const auto table = h.get<std::uint64_t>();
  const auto table_hash = h.get<std::uint64_t>();
  const auto header_hash = h.get<std::uint64_t>();
  if (XXH3_64bits(data, 48) != header_hash) throw InputError(src + ": corrupted: header checksum mismatch");
  if (header_reserved != 0) {
    throw InputError(src + ": corrupted: reserved header field at byte 28 is " + std::to_string(header_reserved) +
                     ", not zero");
  }
  if (h.get<std::uint64_t>() != 0) throw InputError(src + ": corrupted: reserved header bytes are not zero");
  if (version > kFormatVersion) {
    throw InputError(src + ": format version " + std::to_string(version) + " is newer than this tool's " +
                     std::to_string(kFormatVersion) + ": upgrade graspmap");
  }
  if (version == 1) {
    throw InputError(src + ": format version 1 is older than this tool's " + std::to_string(kFormatVersion) +
                     " (its grasps were not checked against the whole hand and carry no contacts): regenerate the map "
                     "with graspmap generate");
  }
  if (version == 2) {
    throw InputError(src + ": format version 2 is older than this tool's " + std::to_string(kFormatVersion) +
                     " (its contact regions grew on the coarse surface samples and carry no region points): "
                     "regenerate the map with graspmap generate");
  }
  if (version < 1) throw InputError(src + ": unsupported format version " + std::to_string(version));
  if (header_size != kHeaderSize)
    throw InputError(src + ": corrupted: header size " + std::to_string(header_size) + ", format version " +
                     std::to_string(version) + "'s is " + std::to_string(kHeaderSize));
  if (file_size != size) {
    throw InputError(src + (size < file_size ? ": truncated: " : ": corrupted: ") + std::to_string(size) +
                     " bytes, the header says " + std::to_string(file_size));
  }
  if (count > 64 || table > size || count * kEntrySize > size - table) throw InputError(src + ": corrupted: section table out of range");
  if (XXH3_64bits(data + table, count * kEntrySize) != table_hash) throw InputError(src + ": corrupted: section table checksum mismatch");
  Sections sec;
  ByteReader t(data + table, count * kEntrySize, src + ": section table");
  for (std::uint32_t s = 0; s < count; ++s) {
    const auto id = t.get<std::uint32_t>();
    const auto entry_reserved = t.get<std::uint32_t>();
    const auto off = t.get<std::uint64_t>();
    const auto len = t.get<std::uint64_t>();
    const auto hash = t.get<std::uint64_t>();
    if (off > size || len > size - off) throw InputError(src + ": corrupted: section " + sectionName(id) + " out of range");
    if (XXH3_64bits(data + off, len) != hash) {
      throw InputError(src + ": corrupted: checksum mismatch in section " + std::string(sectionName(id)));
    }
    if (entry_reserved != 0) {
      throw InputError(src + ": corrupted: reserved field of section table entry " + std::to_string(s) + " (" +
                       sectionName(id) + ") is " + std::to_string(entry_reserved) + ", not zero");
    }
    if (sec.count(id))
      throw InputError(src + ": corrupted: section " + std::string(sectionName(id)) + " appears twice in the table");
    // A section of this version's ids only: one the reader would skip could hold what diff and
    // every command then ignore (a newer writer raises the version).
    if (std::string_view(sectionName(id)) == "UNKNOWN")
      throw InputError(src + ": corrupted: section id " + std::to_string(id) + " is not one of format version " +
                       std::to_string(version) + "'s");
    sec[id] = {data + off, len};
  }
  // Every byte outside the header, table and sections is zero padding: with this check a single
  // flipped byte anywhere in the file is detected.
  {
    std::vector<std::pair<std::size_t, std::size_t>> used{{0, kHeaderSize}, {table, table + count * kEntrySize}};
    for (const auto& [id, span] : sec) {
      const auto off = static_cast<std::size_t>(span.first - data);
      used.emplace_back(off, off + span.second);
    }
    std::sort(used.begin(), used.end());
    std::size_t pos = 0;
    for (const auto& [a, b] : used) {
      for (std::size_t i = pos; i < a; ++i)
        if (data[i] != 0) throw InputError(src + ": corrupted: non-zero padding at byte " + std::to_string(i));
      pos = std::max(pos, b);
    }
    for (std::size_t i = pos; i < size; ++i)
      if (data[i] != 0) throw InputError(src + ": corrupted: non-zero padding at byte " + std::to_string(i));
  }
  for (std::uint32_t id : {kGrid, kFingers, kObject, kVoxels, kPoses, kNearest, kProvenance, kHand, kRegions}) {
    if (!sec.count(id)) throw InputError(src + ": corrupted: section " + std::string(sectionName(id)) + " is missing");
  }
  return sec;
}

/// The counts GRID declares; the sections after it are checked against them.
struct GridCounts {
  std::uint32_t fingers = 0, dofs = 0, record = 0;
  std::uint64_t voxels = 0, valid_voxels = 0, poses = 0;
};

/// GRID (the lattice, the pose layout and the counts) and FINGERS.
GridCounts readGrid(ByteReader g, ByteReader f, std::size_t size, GraspMap& m, const std::string& src) {
  m.origin = getVec(g);
  m.sigma = g.get<double>();
  m.dims.nx = g.get<std::int32_t>();
  m.dims.ny = g.get<std::int32_t>();
  m.dims.nz = g.get<std::int32_t>();
  GridCounts c;
  const auto fingers = c.fingers = g.get<std::uint32_t>();
  const auto dofs = c.dofs = g.get<std::uint32_t>();
  const auto record = c.record = g.get<std::uint32_t>();
  const auto voxels = c.voxels = g.get<std::uint64_t>();
  c.valid_voxels = g.get<std::uint64_t>();  // derived from VOXELS, checked below
  const auto poses = c.poses = g.get<std::uint64_t>();
  m.zone_inscribed = g.get<double>();
  m.zone_circumscribed = g.get<double>();
  g.expectEnd();
  // Each voxel takes 16 bytes (VOXELS and NEAREST) and each pose its record: counts beyond the file
  // are refused before any product of them can wrap.
  if (m.dims.nx <= 0 || m.dims.ny <= 0 || m.dims.nz <= 0 || m.dims.overflows() || voxels != m.dims.size() ||
      voxels > size / 16) {
    throw InputError(src + ": corrupted: bad grid");
  }
  if (fingers > 16 || dofs > 256 || record != poseRecordSize(fingers, dofs)) throw InputError(src + ": corrupted: bad pose layout");
  if (poses > size / record) throw InputError(src + ": corrupted: pose count exceeds the file");
  for (std::uint32_t i = 0; i < fingers; ++i) {
    m.finger_dofs.push_back(f.get<std::uint32_t>());
    m.fingers.push_back(f.bytes(f.get<std::uint32_t>()));
  }
  f.expectEnd();
  return c;
}

/// OBJECT: the object's record and its surface samples.
void readObject(ByteReader o, GraspMap& m, const std::string& src) {
  m.object.center_of_mass = getVec(o);
  m.object.gravity = getVec(o);
  m.object.cylinder_radius = o.get<double>();
  m.object.cylinder_h_top = o.get<double>();
  m.object.cylinder_h_bottom = o.get<double>();
  m.object.bbox_min = getVec(o);
  m.object.bbox_max = getVec(o);
  m.object.torque_scale = o.get<double>();
  const auto ns = o.get<std::uint64_t>();
  if (ns > o.left() / 24) throw InputError(src + ": corrupted: object sample count exceeds its section");
  for (std::uint64_t i = 0; i < ns; ++i) {
    m.object.sample_points.push_back(getVecf(o));
    m.object.sample_normals.push_back(getVecf(o));
  }
  o.expectEnd();
}

/// VOXELS and NEAREST, whose sizes follow from the grid counts, and where POSES' records lie.
void readRecords(const Sections& sec, const GridCounts& counts, GraspMap& m, detail::PoseLayout& layout,
                 const std::string& src) {
  auto reader = [&](std::uint32_t id) {
    const auto& span = sec.at(id);
    return ByteReader(span.first, span.second, src + ": section " + sectionName(id));
  };
  const std::uint64_t voxels = counts.voxels, poses = counts.poses;
  if (sec.at(kVoxels).second != voxels * 8 || sec.at(kNearest).second != voxels * 8 ||
      sec.at(kPoses).second != poses * counts.record) {
    throw InputError(src + ": corrupted: section sizes do not match the grid and pose counts");
  }
  ByteReader v = reader(kVoxels);
  m.voxel_first.resize(voxels);
  m.voxel_count.resize(voxels);
  for (std::size_t i = 0; i < voxels; ++i) {
    m.voxel_first[i] = v.get<std::uint32_t>();
    m.voxel_count[i] = v.get<std::uint32_t>();
  }
  if (counts.valid_voxels != m.validVoxels()) {
    throw InputError(src + ": corrupted: GRID counts " + std::to_string(counts.valid_voxels) +
                     " valid voxels, VOXELS holds " + std::to_string(m.validVoxels()));
  }
  // The section's size is exactly poses x record (checked above): PoseLayout::read reads a record
  // by a cursor without a bounds check per value.
  layout.records = sec.at(kPoses).first;
  layout.count = poses;
  layout.record = counts.record;
  layout.fingers = counts.fingers;
  layout.dofs = counts.dofs;
  ByteReader nr = reader(kNearest);
  m.nearest.resize(voxels);
  m.nearest_distance.resize(voxels);
  for (std::size_t i = 0; i < voxels; ++i) {
    m.nearest[i] = nr.get<std::int32_t>();
    m.nearest_distance[i] = nr.get<float>();
  }
}

/// REGIONS: the region surface, and where every pose's region points lie (their count per pose
/// and finger is in POSES).
void readRegions(ByteReader r, GraspMap& m, detail::PoseLayout& layout, const std::string& src) {
  const auto ns = r.get<std::uint64_t>();
  if (ns > r.left() / 24) throw InputError(src + ": corrupted: region surface count exceeds its section");
  m.object.region_points.resize(ns);
  m.object.region_normals.resize(ns);
  r.need(ns * 24);
  for (std::uint64_t i = 0; i < ns; ++i) {
    r.read(m.object.region_points[i].data(), 12);
    r.read(m.object.region_normals[i].data(), 12);
  }
  const auto total = r.get<std::uint64_t>();
  if (total != r.left() / 4 || r.left() % 4 != 0)
    throw InputError(src + ": corrupted: REGIONS point count does not match its section");
  // Each record's ricr_samples follow its 32 bytes of orientation, position and epsilon.
  std::uint64_t expected = 0;
  if (ns > 0) {
    layout.region_first.resize(layout.count + 1);
    for (std::size_t i = 0; i < layout.count; ++i) {
      layout.region_first[i] = expected;
      const char* at = layout.records + i * layout.record + 32;
      for (std::uint32_t f = 0; f < layout.fingers; ++f) {
        std::uint32_t s;
        std::memcpy(&s, at + 4 * f, 4);
        expected += s;
      }
    }
    layout.region_first[layout.count] = expected;
  }
  if (total != expected)
    throw InputError(src + ": corrupted: REGIONS holds " + std::to_string(total) + " region points, POSES counts " +
                     std::to_string(expected));
  if (total == 0) {
    layout.region_first.clear();
    return;
  }
  layout.regions = r.here();  // the counts sum to the section's size (checked above)
}

/// HAND: the TCP, the hand's name and its proxy spheres.
void readHand(ByteReader hr, GraspMap& m, const std::string& src) {
  m.hand.tcp = getVec(hr);
  const auto nsph = hr.get<std::uint32_t>();
  const auto name_len = hr.get<std::uint32_t>();
  m.hand.name = hr.bytes(name_len);
  if (nsph != hr.left() / 16 || hr.left() % 16 != 0) throw InputError(src + ": corrupted: HAND sphere count does not match its section");
  for (std::uint32_t i = 0; i < nsph; ++i) {
    Eigen::Vector4f sp;
    for (int k = 0; k < 4; ++k) sp[k] = hr.get<float>();
    m.hand.proxy_spheres.push_back(sp);
  }
}

/// PROVENANCE: newline-terminated key=value lines.
void readProvenance(const std::pair<const char*, std::size_t>& span, GraspMap& m, const std::string& src) {
  const auto& [pv, plen] = span;
  std::string text(pv, plen);
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    if (nl == std::string::npos) throw InputError(src + ": corrupted: provenance is not newline-terminated");
    const std::string line = text.substr(pos, nl - pos);
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw InputError(src + ": corrupted: provenance line without '='");
    m.provenance.emplace_back(line.substr(0, eq), line.substr(eq + 1));
    pos = nl + 1;
  }
}

GraspMap decode(const char* data, std::size_t size, const std::string& src) {
  GraspMap m;
  const detail::PoseLayout layout = detail::decodeAllButPoses(data, size, src, m);
  m.poses.resize(layout.count);
  for (std::size_t i = 0; i < layout.count; ++i) layout.read(i, m.poses[i], true);
  m.validate(src);
  return m;
}

}  // namespace

namespace detail {

PoseLayout decodeAllButPoses(const char* data, std::size_t size, const std::string& src, GraspMap& m) {
  const Sections sec = readFrame(data, size, src);
  auto reader = [&](std::uint32_t id) {
    const auto& span = sec.at(id);
    return ByteReader(span.first, span.second, src + ": section " + sectionName(id));
  };
  PoseLayout layout;
  const GridCounts counts = readGrid(reader(kGrid), reader(kFingers), size, m, src);
  readObject(reader(kObject), m, src);
  readRecords(sec, counts, m, layout, src);
  readHand(reader(kHand), m, src);
  readRegions(reader(kRegions), m, layout, src);
  readProvenance(sec.at(kProvenance), m, src);
  return layout;
}

void PoseLayout::read(std::size_t i, PoseRecord& r, bool with_regions) const {
  const char* at = records + i * record;
  const auto take = [&at](auto* out, std::size_t n) {
    if (n > 0) std::memcpy(out, at, n * sizeof(*out));
    at += n * sizeof(*out);
  };
  float q[4];  // w, x, y, z
  take(q, 4);
  r.orientation = Eigen::Quaternionf(q[0], q[1], q[2], q[3]);
  take(r.position.data(), 3);
  take(&r.epsilon, 1);
  r.ricr_samples.resize(fingers);
  r.ricr_area.resize(fingers);
  r.q_goal.resize(dofs);
  r.contacts.resize(fingers);
  take(r.ricr_samples.data(), fingers);
  take(r.ricr_area.data(), fingers);
  take(r.q_goal.data(), dofs);
  take(r.contacts.data(), fingers);
  r.region.clear();
  if (!with_regions || regions == nullptr) return;
  const std::uint64_t first = region_first[i], n = region_first[i + 1] - first;
  r.region.resize(n);
  if (n > 0) std::memcpy(r.region.data(), regions + 4 * first, 4 * n);
}

MappedFile::MappedFile(const std::string& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below as not regular).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path + ": not a regular file");
  }
  noteInput(path);
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    throw InputError(path + ": truncated: empty file");
  }
  // MAP_POPULATE: every page is read (the checksums cover the whole file), so map them at once.
  void* data = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  ::close(fd);
  if (data == MAP_FAILED) throw InputError(path + ": cannot map: " + std::strerror(errno));
  data_ = static_cast<const char*>(data);
  size_ = size;
}

MappedFile::~MappedFile() {
  ::munmap(const_cast<char*>(data_), size_);
}

}  // namespace detail

std::string xxh3Hex(const std::string& bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(XXH3_64bits(bytes.data(), bytes.size())));
  return buf;
}

GraspMap parseMap(const std::string& bytes, const std::string& source) {
  return decode(bytes.data(), bytes.size(), source);
}

GraspMap loadMap(const std::string& path) {
  const detail::MappedFile file(path);
  return decode(file.data(), file.size(), path);
}

void writeMap(const GraspMap& map, const std::string& path) { writeFileAtomic(path, serializeMap(map)); }

}  // namespace graspmap::map
