#include "graspmap/core/shard.hpp"

#include <charconv>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap {

namespace {

/// The whole of `digits` as an unsigned decimal number; false for anything else (empty, a sign,
/// a blank, another character, beyond std::size_t).
bool wholeNumber(std::string_view digits, std::size_t& value) {
  if (digits.empty() || digits.front() < '0' || digits.front() > '9') return false;
  const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  return r.ec == std::errc() && r.ptr == digits.data() + digits.size();
}

}  // namespace

Shard parseShard(std::string_view text, std::string_view field) {
  const auto slash = text.find('/');
  Shard s;
  const bool ok = slash != std::string_view::npos && wholeNumber(text.substr(0, slash), s.index) &&
                  wholeNumber(text.substr(slash + 1), s.count) && s.count >= 1 && s.count <= kMaxShardCount &&
                  s.index < s.count;
  if (!ok) {
    throw InputError(std::string(field) + " = '" + terminalText(std::string(text)) +
                     "': expected I/N with integers 0 <= I < N <= " + std::to_string(kMaxShardCount));
  }
  return s;
}

std::string shardText(const Shard& shard) {
  return std::to_string(shard.index) + "/" + std::to_string(shard.count);
}

}  // namespace graspmap
