#pragma once
/// "I/N": slice I of N of a run's work (generate --shard, batch --shard, physics --shard, the
/// physics.shard setting of a .gphys shard). One parser for every place that reads it.

#include <cstddef>
#include <string>
#include <string_view>

namespace graspmap {

/// Slice `index` of `count`: the work items k with k % count == index.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  [[nodiscard]] bool contains(std::size_t item) const { return item % count == index; }
  friend bool operator==(const Shard& a, const Shard& b) { return a.index == b.index && a.count == b.count; }
};

/// The largest N of a shard text (as RunControl::validate allows).
inline constexpr std::size_t kMaxShardCount = 100000;

/// "I/N" -> {I, N}: two unsigned decimal integers (digits only: no sign, blank or other character)
/// with 0 <= I < N <= kMaxShardCount. Throws InputError
/// "FIELD = 'TEXT': expected I/N with integers 0 <= I < N <= 100000" (TEXT through terminalText).
[[nodiscard]] Shard parseShard(std::string_view text, std::string_view field = "--shard");

/// "I/N", what parseShard reads back.
[[nodiscard]] std::string shardText(const Shard& shard);

}  // namespace graspmap
