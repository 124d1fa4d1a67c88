#pragma once
/// Little-endian binary fields for the project's file formats (the grasp map, the arm reachability
/// map, the physics results): a writer that appends trivially copyable values and length-prefixed
/// texts, and a bounded reader that never reads past its end. Every error is an InputError
/// "<where>: <reason>", where `where` names the file (and the section) being read.
///
/// The formats are little-endian; the fields are copied as the host stores them, so the build
/// refuses a big-endian host rather than writing files other machines would misread.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include "graspmap/core/error.hpp"

namespace graspmap {

static_assert(std::endian::native == std::endian::little,
              "graspmap's file formats are little-endian and written by memcpy: a big-endian host is not supported");

/// Appends fields to `buf`.
class ByteWriter {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  /// A text as its u32 byte count, then its bytes.
  void putText(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size()));
    buf += s;
  }
  std::string buf;
};

/// Reads fields from [data, data + size) in order.
class ByteReader {
 public:
  ByteReader(const char* data, std::size_t size, std::string where)
      : data_(data), size_(size), where_(std::move(where)) {}
  ByteReader(const std::string& bytes, std::string where) : ByteReader(bytes.data(), bytes.size(), std::move(where)) {}

  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  /// The next n bytes.
  std::string bytes(std::size_t n) {
    need(n);
    std::string s(data_ + at_, n);
    at_ += n;
    return s;
  }
  /// A text written by ByteWriter::putText; a byte count above max_bytes is refused as corruption
  /// before anything is allocated.
  std::string text(std::size_t max_bytes) {
    const auto n = get<std::uint32_t>();
    if (n > max_bytes)
      throw InputError(where_ + ": corrupted: a text field of " + std::to_string(n) + " bytes (at most " +
                       std::to_string(max_bytes) + ")");
    return bytes(n);
  }
  /// Throws "<where>: truncated (...)" unless n more bytes are left.
  void need(std::size_t n) const {
    if (n > left())
      throw InputError(where_ + ": truncated (" + std::to_string(n) + " bytes needed at offset " + std::to_string(at_) +
                       ", " + std::to_string(left()) + " left)");
  }
  /// Copies the next n bytes to `out` (checked like a get).
  void read(void* out, std::size_t n) {
    need(n);
    if (n > 0) std::memcpy(out, data_ + at_, n);
    at_ += n;
  }
  /// Skips n bytes (checked like a read).
  void skip(std::size_t n) {
    need(n);
    at_ += n;
  }
  /// Throws "<where>: corrupted: N bytes after its fields" unless every byte was read.
  void expectEnd() const {
    if (left() != 0) throw InputError(where_ + ": corrupted: " + std::to_string(left()) + " bytes after its fields");
  }
  [[nodiscard]] std::size_t offset() const { return at_; }
  [[nodiscard]] std::size_t left() const { return size_ - at_; }
  /// The next byte to read (the remaining left() bytes start here).
  [[nodiscard]] const char* here() const { return data_ + at_; }
  [[nodiscard]] const char* current() const { return data_ + at_; }
  [[nodiscard]] const std::string& where() const { return where_; }

 private:
  const char* data_;
  std::size_t size_;
  std::size_t at_ = 0;
  std::string where_;
};

}  // namespace graspmap
