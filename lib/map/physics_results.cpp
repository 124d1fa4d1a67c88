// The physics results sidecar (include/graspmap/map/physics_results.hpp, docs/physics.md "Results file").
#include "graspmap/map/physics_results.hpp"

#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <type_traits>

#include "graspmap/core/bytes.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"
#include "graspmap/core/shard.hpp"

namespace graspmap::map {

namespace {

constexpr char kMagic[8] = {'G', 'M', 'P', 'H', 'Y', 'S', 'I', 'C'};
// Version 2: the collision-free pre-grasp (failure code 9, the record's pre-grasp back-off) and
// the 1 mm start gate. Version 1 files hold verdicts of the older protocol and are refused.
// Version 3: the robustness counts (u8 trials, u8 held, u16 reserved) end each record; version 2
// files are read as not measured.
constexpr std::uint32_t kVersion = 3;
constexpr std::size_t kRecordSizeV2 = 8 + 4 * (7 + 18 + 12);  // bytes per pose record, version 2
constexpr std::size_t kRecordSize = kRecordSizeV2 + 4;        // version 3
constexpr std::uint32_t kMaxText = 1u << 16;                  // settings key/value length bound

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

const char* failureName(std::uint8_t code) noexcept {
  static constexpr const char* kNames[] = {"none",
                                           "penetration at the start",
                                           "penetration at q_goal",
                                           "simulation unstable",
                                           "contact buffers full",
                                           "moved under a push",
                                           "turned under a push",
                                           "moved under a torque",
                                           "turned under a torque",
                                           "no clear pre-grasp"};
  static_assert(std::size(kNames) == kPhysicsFailureCodes);
  return code < std::size(kNames) ? kNames[code] : "unknown";
}

float PhysicsPoseResult::worstDisplacement() const {
  return *std::max_element(displacement.begin(), displacement.end());
}
float PhysicsPoseResult::worstRotation() const {
  return *std::max_element(rotation.begin(), rotation.end());
}
double PhysicsPoseResult::robustness() const {
  return robustness_trials == 0 ? -1.0 : static_cast<double>(robustness_held) / robustness_trials;
}

int PhysicsResults::muIndex(double value) const {
  for (std::size_t m = 0; m < mu.size(); ++m) {
    if (mu[m] == value) return static_cast<int>(m);
  }
  return -1;
}

std::size_t PhysicsResults::passed(std::size_t m) const {
  return static_cast<std::size_t>(
      std::count_if(results.at(m).begin(), results.at(m).end(), [](const auto& r) { return r.pass; }));
}

void PhysicsResults::validate(const std::string& source) const {
  if (map_xxh3.size() != 16) throw InputError(source + ": map xxh3 '" + map_xxh3 + "' is not 16 hex digits");
  if (mu.empty()) throw InputError(source + ": no friction value");
  for (const double v : mu) {
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError(source + ": friction " + std::to_string(v) + ": must be > 0");
  }
  if (results.size() != mu.size()) {
    throw InputError(source + ": " + std::to_string(results.size()) + " result sets for " + std::to_string(mu.size()) +
                     " friction values");
  }
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (poses[k] >= map_poses) {
      throw InputError(source + ": pose " + std::to_string(poses[k]) + " out of range (the map has " +
                       std::to_string(map_poses) + " poses)");
    }
    if (k > 0 && poses[k] <= poses[k - 1])
      throw InputError(source + ": pose indices not ascending at " + std::to_string(poses[k]));
  }
  for (const auto& set : results) {
    if (set.size() != poses.size())
      throw InputError(source + ": a result set has " + std::to_string(set.size()) + " records for " +
                       std::to_string(poses.size()) + " poses");
    for (std::size_t k = 0; k < set.size(); ++k) {
      const PhysicsPoseResult& r = set[k];
      if (r.pose != poses[k])
        throw InputError(source + ": record " + std::to_string(k) + " is of pose " + std::to_string(r.pose));
      if (r.failure >= kPhysicsFailureCodes || r.torque_failure >= kPhysicsFailureCodes)
        throw InputError(source + ": pose " + std::to_string(r.pose) + ": unknown failure code");
      if (r.pass != (r.failure == 0))
        throw InputError(source + ": pose " + std::to_string(r.pose) + ": pass and failure disagree");
      if (r.failure_direction < -1 || r.failure_direction > 5 || r.torque_failure_direction < -1 ||
          r.torque_failure_direction > 5) {
        throw InputError(source + ": pose " + std::to_string(r.pose) + ": direction out of range");
      }
      if (r.robustness_held > r.robustness_trials)
        throw InputError(source + ": pose " + std::to_string(r.pose) + ": more robustness trials held than run");
    }
  }
}

std::string serializePhysicsResults(const PhysicsResults& r) {
  r.validate("physics results");
  ByteWriter w;
  w.buf.append(kMagic, sizeof kMagic);
  w.put<std::uint32_t>(kVersion);
  w.put<std::uint32_t>(0);  // reserved
  w.put<std::uint64_t>(std::stoull(r.map_xxh3, nullptr, 16));
  w.put<std::uint32_t>(r.map_poses);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(r.mu.size()));
  for (const double v : r.mu) w.put<double>(v);
  w.put<std::uint32_t>(static_cast<std::uint32_t>(r.settings.size()));
  for (const auto& [k, v] : r.settings) {
    w.putText(k);
    w.putText(v);
  }
  w.put<std::uint32_t>(static_cast<std::uint32_t>(r.poses.size()));
  for (const std::uint32_t p : r.poses) w.put<std::uint32_t>(p);
  for (const auto& set : r.results) {
    for (const PhysicsPoseResult& p : set) {
      const std::size_t before = w.buf.size();
      w.put<std::uint8_t>(p.pass ? 1 : 0);
      w.put<std::uint8_t>(p.failure);
      w.put<std::int8_t>(p.failure_direction);
      w.put<std::uint8_t>(
          static_cast<std::uint8_t>((p.simulated ? 1 : 0) | (p.torque_tested ? 2 : 0) | (p.torque_pass ? 4 : 0)));
      w.put<std::uint8_t>(p.torque_failure);
      w.put<std::int8_t>(p.torque_failure_direction);
      w.put<std::uint16_t>(p.contacts);
      for (const float v : {p.penetration_start, p.penetration_goal, p.closing_displacement, p.closing_rotation,
                            p.closing_settle_time, p.pregrasp_backoff, p.pregrasp_opening}) {
        w.put<float>(v);
      }
      for (const auto* a : {&p.displacement, &p.rotation, &p.settle_time, &p.torque_displacement, &p.torque_rotation}) {
        for (const float v : *a) w.put<float>(v);
      }
      w.put<std::uint8_t>(p.robustness_trials);
      w.put<std::uint8_t>(p.robustness_held);
      w.put<std::uint16_t>(0);  // reserved
      if (w.buf.size() - before != kRecordSize) throw std::logic_error("physics results: record size");
    }
  }
  w.put<std::uint64_t>(XXH3_64bits(w.buf.data(), w.buf.size()));
  return w.buf;
}

PhysicsResults parsePhysicsResults(const std::string& bytes, const std::string& source) {
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw InputError(source + ": not a graspmap physics results file (bad magic)");
  }
  if (bytes.size() < sizeof kMagic + 4 + 8)
    throw InputError(source + ": truncated (" + std::to_string(bytes.size()) + " bytes)");
  std::uint32_t version = 0;
  std::memcpy(&version, bytes.data() + sizeof kMagic, 4);
  if (version > kVersion) {
    throw InputError(source + ": format version " + std::to_string(version) + " is newer than this tool's " +
                     std::to_string(kVersion));
  }
  if (version < 1) throw InputError(source + ": format version 0 is not a valid version");
  if (version < 2) {
    throw InputError(source + ": format version " + std::to_string(version) +
                     " holds verdicts of the protocol before the collision-free pre-grasp and the 1 mm start gate "
                     "(format 2): rerun graspmap physics");
  }
  const std::size_t record_size = version == 2 ? kRecordSizeV2 : kRecordSize;
  const std::size_t body = bytes.size() - 8;
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, 8);
  // Lengths first (a truncated file names itself as such), then the checksum.
  ByteReader rd(bytes.data(), body, source);
  (void)rd.get<std::array<char, 8>>();
  (void)rd.get<std::uint32_t>();
  (void)rd.get<std::uint32_t>();
  PhysicsResults r;
  const auto map_hash = rd.get<std::uint64_t>();
  r.map_poses = rd.get<std::uint32_t>();
  const auto n_mu = rd.get<std::uint32_t>();
  if (n_mu == 0 || n_mu > 64) {
    if (XXH3_64bits(bytes.data(), body) != stored) throw InputError(source + ": corrupted: checksum mismatch");
    throw InputError(source + ": " + std::to_string(n_mu) + " friction values (1 to 64 allowed)");
  }
  rd.need(8ull * n_mu);
  for (std::uint32_t m = 0; m < n_mu; ++m) r.mu.push_back(rd.get<double>());
  const auto n_settings = rd.get<std::uint32_t>();
  if (n_settings > 4096) {
    if (XXH3_64bits(bytes.data(), body) != stored) throw InputError(source + ": corrupted: checksum mismatch");
    throw InputError(source + ": " + std::to_string(n_settings) + " settings (at most 4096)");
  }
  for (std::uint32_t k = 0; k < n_settings; ++k) {
    std::string key = rd.text(kMaxText);
    std::string value = rd.text(kMaxText);
    r.settings.emplace_back(std::move(key), std::move(value));
  }
  const auto n_poses = rd.get<std::uint32_t>();
  rd.need(4ull * n_poses);
  rd.need(4ull * n_poses + static_cast<unsigned long long>(n_mu) * n_poses * record_size);
  if (rd.offset() + 4ull * n_poses + static_cast<unsigned long long>(n_mu) * n_poses * record_size != body) {
    if (XXH3_64bits(bytes.data(), body) != stored) throw InputError(source + ": corrupted: checksum mismatch");
    throw InputError(source + ": corrupted: trailing bytes after the records");
  }
  if (XXH3_64bits(bytes.data(), body) != stored) throw InputError(source + ": corrupted: checksum mismatch");
  r.map_xxh3 = hex(map_hash);
  r.poses.resize(n_poses);
  for (auto& p : r.poses) p = rd.get<std::uint32_t>();
  r.results.resize(n_mu);
  for (auto& set : r.results) {
    set.resize(n_poses);
    for (std::size_t k = 0; k < n_poses; ++k) {
      PhysicsPoseResult& p = set[k];
      p.pose = r.poses[k];
      p.pass = rd.get<std::uint8_t>() != 0;
      p.failure = rd.get<std::uint8_t>();
      p.failure_direction = rd.get<std::int8_t>();
      const auto flags = rd.get<std::uint8_t>();
      p.simulated = (flags & 1) != 0;
      p.torque_tested = (flags & 2) != 0;
      p.torque_pass = (flags & 4) != 0;
      p.torque_failure = rd.get<std::uint8_t>();
      p.torque_failure_direction = rd.get<std::int8_t>();
      p.contacts = rd.get<std::uint16_t>();
      for (float* v : {&p.penetration_start, &p.penetration_goal, &p.closing_displacement, &p.closing_rotation,
                       &p.closing_settle_time, &p.pregrasp_backoff, &p.pregrasp_opening}) {
        *v = rd.get<float>();
      }
      for (auto* a : {&p.displacement, &p.rotation, &p.settle_time, &p.torque_displacement, &p.torque_rotation}) {
        for (float& v : *a) v = rd.get<float>();
      }
      if (version >= 3) {
        p.robustness_trials = rd.get<std::uint8_t>();
        p.robustness_held = rd.get<std::uint8_t>();
        (void)rd.get<std::uint16_t>();  // reserved
      }
    }
  }
  r.validate(source);
  return r;
}

PhysicsResults loadPhysicsResults(const std::string& path) {
  return parsePhysicsResults(readFile(path), path);
}

void checkResultsMatchMap(const PhysicsResults& r, const std::string& source, const std::string& map_xxh3,
                          std::size_t map_poses, const std::string& map_name) {
  if (r.map_xxh3 != map_xxh3 || r.map_poses != map_poses) {
    throw InputError(source + ": physics results of another map (map xxh3 " + r.map_xxh3 + ", " +
                     std::to_string(r.map_poses) + " poses; " + map_name + " has xxh3 " + map_xxh3 + ", " +
                     std::to_string(map_poses) + " poses)");
  }
}

PhysicsResults mergePhysicsShards(const std::vector<PhysicsResults>& shards, const std::vector<std::string>& names) {
  if (shards.empty() || shards.size() != names.size()) throw InputError("physics-merge: no shard files");
  auto shardOf = [&](std::size_t k) {
    const auto& st = shards[k].settings;
    if (st.empty() || st.back().first != "physics.shard") {
      throw InputError(names[k] + ": not a shard (no physics.shard setting: written without --shard I/N)");
    }
    return parseShard(st.back().second, names[k] + ": physics.shard");  // N <= kMaxShardCount
  };
  const std::size_t count = shardOf(0).count;
  std::vector<int> seen(count, -1);
  PhysicsResults out = shards[0];
  out.settings.pop_back();
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const auto [index, n] = shardOf(k);  // Shard{index, count}
    if (n != count || index >= count) {
      throw InputError(names[k] + ": shard " + shards[k].settings.back().second + " of another split than " + names[0] +
                       "'s " + shards[0].settings.back().second);
    }
    if (seen[index] >= 0) {
      throw InputError(names[k] + ": shard " + std::to_string(index) + "/" + std::to_string(count) +
                       " given twice (also " + names[static_cast<std::size_t>(seen[index])] + ")");
    }
    seen[index] = static_cast<int>(k);
    const PhysicsResults& r = shards[k];
    std::vector<std::pair<std::string, std::string>> settings(r.settings.begin(), r.settings.end() - 1);
    if (r.map_xxh3 != out.map_xxh3 || r.map_poses != out.map_poses || r.mu != out.mu || settings != out.settings) {
      throw InputError(names[k] + ": not of the same physics run as " + names[0] +
                       " (map, friction values or settings differ)");
    }
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (seen[i] < 0)
      throw InputError("physics-merge: shard " + std::to_string(i) + "/" + std::to_string(count) + " is missing");
  }
  // Every pose of every shard, in ascending pose order with its records.
  std::vector<std::pair<std::uint32_t, std::size_t>> order;  // pose, shard
  for (std::size_t k = 0; k < shards.size(); ++k) {
    for (const std::uint32_t p : shards[k].poses) order.emplace_back(p, k);
  }
  std::sort(order.begin(), order.end());
  for (std::size_t j = 1; j < order.size(); ++j) {
    if (order[j].first == order[j - 1].first) {
      throw InputError(names[order[j].second] + ": pose " + std::to_string(order[j].first) + " is also in " +
                       names[order[j - 1].second]);
    }
  }
  std::string selected;
  for (const auto& [key, value] : out.settings) {
    if (key == "physics.selected") selected = value;
  }
  if (selected.empty() || std::to_string(order.size()) != selected) {
    throw InputError("physics-merge: the shards hold " + std::to_string(order.size()) + " poses, the run selected " +
                     (selected.empty() ? "an unknown number" : selected));
  }
  out.poses.clear();
  for (auto& set : out.results) set.clear();
  std::vector<std::size_t> next(shards.size(), 0);
  for (const auto& [pose, k] : order) {
    out.poses.push_back(pose);
    for (std::size_t m = 0; m < out.mu.size(); ++m) out.results[m].push_back(shards[k].results[m][next[k]]);
    ++next[k];
  }
  out.validate("physics-merge");
  return out;
}

std::vector<std::uint8_t> passMask(const PhysicsResults& r, std::size_t m) {
  std::vector<std::uint8_t> mask(r.map_poses, 1);
  for (const PhysicsPoseResult& p : r.results.at(m)) {
    if (!p.pass) mask[p.pose] = 0;
  }
  return mask;
}

}  // namespace graspmap::map
