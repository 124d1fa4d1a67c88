#pragma once
// Private to graspmap::io: typed access to YAML fields with errors "file:line: field: problem",
// shared by the hand, replay-script and configuration parsers.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "../core/yaml_document.hpp"
#include "graspmap/core/error.hpp"

namespace graspmap::io::detail {

using graspmap::detail::loadSingleDocument;

struct YamlFields {
  std::string source;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& path, const std::string& what) const {
    std::string where = source;
    if (n && n.Mark().line >= 0) where.append(":").append(std::to_string(n.Mark().line + 1));  // GCC 12 -Wrestrict
    throw InputError(where + ": " + path + ": " + what);
  }
  /// n must be a mapping whose keys are all in `allowed`, each once (yaml-cpp would keep the
  /// first of two equal keys silently).
  void keys(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed) const {
    if (!n.IsMap()) fail(n, path, "must be a mapping");
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) fail(kv.first, path, "a key must be a plain name");
      const auto k = kv.first.Scalar();
      if (!seen.insert(k).second) fail(kv.first, path + "." + k, "duplicate key");
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, path + "." + k, "unknown key (allowed: " + list + ")");
      }
    }
  }
  double number(const YAML::Node& n, const std::string& path) const {
    if (!n || !n.IsScalar()) fail(n, path, "must be a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, path, "'" + n.Scalar() + "' is not a number");
    }
    if (!std::isfinite(v)) fail(n, path, "must be finite");
    return v;
  }
  /// A whole non-negative integer (no sign, no fraction, no exponent), below 2^64.
  std::uint64_t unsignedInteger(const YAML::Node& n, const std::string& path) const {
    if (!n || !n.IsScalar()) fail(n, path, "must be an integer >= 0");
    const std::string& t = n.Scalar();
    std::uint64_t v = 0;
    bool ok = !t.empty() && t.size() <= 20;
    for (const char ch : t) {
      if (ch < '0' || ch > '9') ok = false;
      if (!ok) break;
      const std::uint64_t d = static_cast<std::uint64_t>(ch - '0');
      if (v > (~std::uint64_t{0} - d) / 10) ok = false;
      v = v * 10 + d;
    }
    if (!ok) fail(n, path, "'" + t + "' is not an integer in [0, 2^64)");
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& path) const {
    if (!n || !n.IsScalar()) fail(n, path, "must be a string");
    return n.as<std::string>();
  }
  /// A list of exactly `size` finite numbers.
  Eigen::VectorXd vector(const YAML::Node& n, const std::string& path, int size) const {
    if (!n || !n.IsSequence() || static_cast<int>(n.size()) != size) {
      fail(n, path, "must be a list of " + std::to_string(size) + " numbers");
    }
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = number(n[static_cast<std::size_t>(i)], path + "[" + std::to_string(i) + "]");
    return v;
  }
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& path) const { return vector(n, path, 3); }
  YAML::Node required(const YAML::Node& parent, const std::string& key, const std::string& path) const {
    const YAML::Node n = parent[key];
    if (!n) fail(parent, path + "." + key, "missing (required)");
    return n;
  }
};

}  // namespace graspmap::io::detail
