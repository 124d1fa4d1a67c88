#include "graspmap/generate/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::generate {

void parseGenerateConfig(const std::string& text, const std::string& source, GenerateConfig& c) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (!root || root.IsNull()) return;  // empty, or comments only: the defaults
  if (!root.IsMap()) throw InputError(source + ": the configuration must be a YAML mapping");
  const std::set<std::string> keys{"sigma", "orientations", "mu", "edges", "quality_fraction", "fingers",
                                   "sample_spacing", "workspace_resolution", "sdf_resolution", "prototype_tries",
                                   "prototype_rounds", "prototype_candidates", "search", "seed", "threads"};
  auto where = [&](const YAML::Node& n, const std::string& k) {
    return source + ":" + std::to_string(n.Mark().line + 1) + ": generate." + k;
  };
  auto& o = c.options;
  std::set<std::string> seen;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw InputError(where(kv.first, "?") + ": a key must be a plain name");
    const std::string k = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    if (!keys.count(k)) throw InputError(where(kv.first, k) + ": unknown key");
    if (!seen.insert(k).second) throw InputError(where(kv.first, k) + ": duplicate key");
    try {
      if (k == "fingers") {
        if (!v.IsSequence() || v.size() == 0) throw InputError(where(v, k) + ": must be a non-empty list of finger names");
        o.fingers.clear();
        for (const auto& f : v) {
          if (!f.IsScalar()) throw InputError(where(f, k) + ": must be a list of finger names");
          o.fingers.push_back(f.Scalar());
        }
        continue;
      }
      if (k == "search") {
        o.search = generate::parseSearchMode(v.IsScalar() ? v.Scalar() : std::string(), where(v, k));
        continue;
      }
      if (!v.IsScalar()) throw InputError(where(v, k) + ": must be a number");
      if (k == "orientations" || k == "edges" || k == "prototype_tries" || k == "prototype_rounds" ||
          k == "prototype_candidates" || k == "threads") {
        const int x = v.as<int>();
        if (k == "orientations") o.orientations = x;
        if (k == "edges") o.edges = x;
        if (k == "prototype_tries") o.prototype_tries = x;
        if (k == "prototype_rounds") o.prototype_rounds = x;
        if (k == "prototype_candidates") o.prototype_candidates = x;
        if (k == "threads") o.threads = x;
      } else if (k == "seed") {
        o.seed = v.as<std::uint64_t>();
      } else {
        const double x = v.as<double>();
        if (!std::isfinite(x)) throw InputError(where(v, k) + ": must be finite");
        if (k == "sigma") o.sigma = x;
        if (k == "mu") o.mu = x;
        if (k == "quality_fraction") o.quality_fraction = x;
        if (k == "sample_spacing") c.sample_spacing = x;
        if (k == "workspace_resolution") o.workspace_resolution = x;
        if (k == "sdf_resolution") o.sdf_resolution = x;
      }
    } catch (const YAML::Exception&) {
      throw InputError(where(v, k) + ": '" + v.Scalar() + "' is not a valid value");
    }
  }
  try {
    o.validate();
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  }
  if (!(c.sample_spacing >= 0.0005 && c.sample_spacing <= 0.05)) {
    throw InputError(source + ": generate.sample_spacing = " + numberText(c.sample_spacing) +
                     ": must be in [0.0005, 0.05] m");
  }
}

}  // namespace graspmap::generate
