#include "graspmap/generate/batch_manifest.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "graspmap/core/format.hpp"
#include "graspmap/core/require.hpp"

namespace graspmap::generate {

namespace {

/// Longest map name: OUT/<name>.gmap.ckpt.tmp-<pid> must stay within NAME_MAX (255 bytes).
constexpr std::size_t kMaxNameBytes = 200;

std::string manyErrors(const std::vector<std::string>& errors) {
  if (errors.empty()) return "batch manifest: refused";
  std::string what = errors.front();
  if (errors.size() > 1) what += " (and " + std::to_string(errors.size() - 1) + " more bad entries)";
  return what;
}

/// Why `name` cannot be a map's file name ("" when it can).
std::string badName(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name == "." || name == ".." || name.find_first_of("/'\"") != std::string::npos)
    return "must be a file name without '/' or quotes";
  if (hasControlCharacter(name)) return "must be a file name without control characters";
  if (name.size() > kMaxNameBytes) return "must be at most " + std::to_string(kMaxNameBytes) + " bytes long";
  return {};
}

/// The words of one line, its comment removed.
std::vector<std::string> wordsOf(std::string line) {
  if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
  std::istringstream ls(line);
  std::vector<std::string> words;
  for (std::string w; ls >> w;) words.push_back(w);
  return words;
}

/// A whole finite number, as std::stod reads it.
double number(const std::string& where, const std::string& opt, const std::string& val) {
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(val, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != val.size() || !std::isfinite(v))
    throw InputError(where + ": " + opt + " = '" + terminalText(val) + "' is not a finite number");
  return v;
}

/// A whole integer in [1, 100000].
int integer(const std::string& where, const std::string& opt, const std::string& val) {
  long long v = 0;
  const auto r = std::from_chars(val.data(), val.data() + val.size(), v);
  if (r.ec != std::errc() || r.ptr != val.data() + val.size() || v < 1 || v > 100000)
    throw InputError(where + ": " + opt + " = '" + terminalText(val) + "': must be an integer in [1, 100000]");
  return static_cast<int>(v);
}

/// Sets one per-object option of `entry` (its name through `name`).
void applyOption(BatchEntry& entry, const std::string& opt, const std::string& val, std::string& name) {
  const std::string& where = entry.where;
  GenerateOverrides& g = entry.overrides;
  if (opt == "--scale") {
    entry.scale = number(where, opt, val);
    try {
      requireAbove("--scale", *entry.scale, 0.0);
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
  } else if (opt == "--sigma") {
    g.sigma = number(where, opt, val);
  } else if (opt == "--mu") {
    g.mu = number(where, opt, val);
  } else if (opt == "--orientations") {
    g.orientations = integer(where, opt, val);
  } else if (opt == "--fingers") {
    g.fingers = val;
  } else if (opt == "--name") {
    // No quoting: --name '' is the two-character name '', not an empty one, and is refused.
    if (const std::string rule = badName(val); !rule.empty())
      throw InputError(where + ": --name = '" + terminalText(val) + "': " + rule);
    name = val;
  } else {
    throw InputError(where + ": unknown per-object option '" + terminalText(opt) +
                     "' (--scale, --sigma, --orientations, --mu, --fingers, --name)");
  }
}

/// One entry from the words of its line; throws InputError starting with entry.where.
void parseEntry(BatchEntry& entry, const std::vector<std::string>& words, const std::string& base_dir,
                const BatchManifestContext& context) {
  entry.object = words[0];
  if (hasControlCharacter(entry.object))
    throw InputError(entry.where + ": object file '" + terminalText(entry.object) + "' holds a control character");
  std::filesystem::path obj(entry.object);
  if (obj.is_relative()) obj = std::filesystem::path(base_dir) / obj;
  entry.object_path = obj.string();
  std::string name = obj.stem().string();
  bool named = false;
  std::set<std::string> given;  // an option given twice would let the last one win unseen
  for (std::size_t k = 1; k < words.size(); ++k) {
    const std::string& opt = words[k];
    if (k + 1 >= words.size()) throw InputError(entry.where + ": option " + terminalText(opt) + " needs a value");
    if (!given.insert(opt).second) throw InputError(entry.where + ": option " + terminalText(opt) + " given twice");
    applyOption(entry, opt, words[++k], name);
    named |= opt == "--name";
  }
  if (!named) {
    if (const std::string rule = badName(name); !rule.empty())
      throw InputError(entry.where + ": " + terminalText(entry.object) + " gives the map name '" + terminalText(name) +
                       "', which " + rule + "; give it --name NAME");
  }
  entry.name = name;
  entry.map_path = (std::filesystem::path(context.out_dir) / (name + ".gmap")).string();
  try {
    GenerateOptions o = context.defaults;
    entry.overrides.applyTo(o);
    o.validate();
  } catch (const InputError& e) {
    throw InputError(entry.where + ": " + e.what());
  }
}

}  // namespace

BatchManifestError::BatchManifestError(std::vector<std::string> errors)
    : InputError(manyErrors(errors)), errors_(std::move(errors)) {}

BatchManifest parseBatchManifest(const std::string& text, const std::string& base_dir,
                                 const BatchManifestContext& context) {
  BatchManifest manifest;
  std::vector<std::string> errors;
  std::map<std::string, std::size_t> by_name;  // map name -> entry
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::vector<std::string> words = wordsOf(line);
    if (words.empty()) continue;
    BatchEntry entry;
    entry.index = manifest.entries.size();
    entry.line = lineno;
    entry.where = context.source + ":" + std::to_string(lineno);
    try {
      parseEntry(entry, words, base_dir, context);
      const auto [it, fresh] = by_name.emplace(entry.name, entry.index);
      if (!fresh) {
        const BatchEntry& first = manifest.entries[it->second];
        throw InputError(entry.where + ": " + terminalText(entry.object) + " writes " + terminalText(entry.map_path) +
                         ", as does " + first.where + " (" + terminalText(first.object) +
                         "); give one of them --name NAME");
      }
    } catch (const InputError& e) {
      errors.emplace_back(e.what());
    }
    manifest.entries.push_back(std::move(entry));
  }
  if (!errors.empty()) throw BatchManifestError(std::move(errors));
  return manifest;
}

}  // namespace graspmap::generate
