#pragma once
/// The file format of the graspability map (docs/map-format.md): versioned little-endian binary,
/// a header, a section table with an xxh3-64 checksum per section, 64-byte aligned fixed-layout
/// sections (mmap-friendly), written atomically. Links Eigen and libxxhash only, so that a
/// robot controller can embed the reader. The map itself (GraspMap, its records, validate) is
/// map/grasp_map.hpp, included here so that users of the reader and writer get it.

#include <cstdint>
#include <string>

#include "graspmap/map/grasp_map.hpp"

namespace graspmap::map {

inline constexpr std::uint32_t kFormatVersion = 3;

/// Bytes of the file (deterministic: the same map gives the same bytes).
[[nodiscard]] std::string serializeMap(const GraspMap& map);
/// Atomic write (temp file, fsync, rename).
void writeMap(const GraspMap& map, const std::string& path);

/// Parses and checks bytes (magic, version, sizes, every checksum, consistency). Throws InputError
/// that says which check failed: "truncated", "checksum mismatch in section POSES", "not a graspmap
/// file (bad magic)", "format version 7 is newer than this tool's 2"; version-1 files are refused with
/// "regenerate".
[[nodiscard]] GraspMap parseMap(const std::string& bytes, const std::string& source);

/// xxh3-64 of bytes as 16 lower-case hex digits (provenance hashes).
[[nodiscard]] std::string xxh3Hex(const std::string& bytes);

/// Maps the file read-only (mmap), verifies it in place (sizes and every checksum, no read copy),
/// then decodes it into a GraspMap. Throws InputError as parseMap does, naming the path.
[[nodiscard]] GraspMap loadMap(const std::string& path);

}  // namespace graspmap::map
