#include "graspmap/generate/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "../core/yaml_document.hpp"
#include "graspmap/core/error.hpp"
#include "graspmap/core/format.hpp"

namespace graspmap::generate {

void GenerateOverrides::applyTo(GenerateOptions& o) const {
  if (sigma) o.sigma = *sigma;
  if (mu) o.mu = *mu;
  if (orientations) o.orientations = *orientations;
  if (threads) o.threads = *threads;
  if (!fingers.empty()) {
    o.fingers.clear();  // "a,b,c" -> a, b, c (as std::getline splits: a trailing comma adds no name)
    std::istringstream in(fingers);
    for (std::string name; std::getline(in, name, ',');) o.fingers.push_back(name);
  }
  if (!search.empty()) o.search = parseSearchMode(search, "--search");
}

void parseGenerateConfig(const std::string& text, const std::string& source, GenerateConfig& c) {
  const YAML::Node root = graspmap::detail::loadSingleDocument(text, source);
  if (!root || root.IsNull()) return;  // empty, or comments only: the defaults
  if (!root.IsMap()) throw InputError(source + ": the configuration must be a YAML mapping");
  auto where = [&](const YAML::Node& n, const std::string& k) {
    return source + ":" + std::to_string(n.Mark().line + 1) + ": generate." + k;
  };
  auto& o = c.options;
  // The numeric fields by key; "fingers", "search" and "seed" are read on their own below.
  const std::map<std::string, int*> ints{{"orientations", &o.orientations},
                                         {"edges", &o.edges},
                                         {"prototype_tries", &o.prototype_tries},
                                         {"prototype_rounds", &o.prototype_rounds},
                                         {"prototype_candidates", &o.prototype_candidates},
                                         {"threads", &o.threads}};
  const std::map<std::string, double*> doubles{{"sigma", &o.sigma},
                                               {"mu", &o.mu},
                                               {"quality_fraction", &o.quality_fraction},
                                               {"icr_spacing", &o.icr_spacing},
                                               {"sample_spacing", &c.sample_spacing},
                                               {"workspace_resolution", &o.workspace_resolution},
                                               {"sdf_resolution", &o.sdf_resolution}};
  auto known = [&](const std::string& k) {
    return ints.count(k) || doubles.count(k) || k == "fingers" || k == "search" || k == "seed";
  };
  std::set<std::string> seen;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) throw InputError(where(kv.first, "?") + ": a key must be a plain name");
    const std::string k = kv.first.Scalar();
    const YAML::Node& v = kv.second;
    if (!known(k)) throw InputError(where(kv.first, k) + ": unknown key");
    if (!seen.insert(k).second) throw InputError(where(kv.first, k) + ": duplicate key");
    try {
      if (k == "fingers") {
        if (!v.IsSequence() || v.size() == 0)
          throw InputError(where(v, k) + ": must be a non-empty list of finger names");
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
      if (const auto i = ints.find(k); i != ints.end()) {
        *i->second = v.as<int>();
      } else if (k == "seed") {
        o.seed = v.as<std::uint64_t>();
      } else {
        const double x = v.as<double>();
        if (!std::isfinite(x)) throw InputError(where(v, k) + ": must be finite");
        *doubles.at(k) = x;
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
