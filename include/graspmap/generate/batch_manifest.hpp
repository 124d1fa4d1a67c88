#pragma once
/// The manifest of `graspmap batch` (docs/scale-out.md): one object file per line, then optional
/// per-object options (--scale, --sigma, --orientations, --mu, --fingers, --name); '#' starts a
/// comment; words are separated by blanks and there is no quoting. The map of an entry is
/// OUT/<name>.gmap, name = --name or the object file's stem. The whole manifest is checked before
/// any map is started: a bad entry found when its turn came would waste the maps before it.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "graspmap/core/error.hpp"
#include "graspmap/generate/config.hpp"
#include "graspmap/generate/generate.hpp"

namespace graspmap::generate {

/// One object of the manifest, checked.
struct BatchEntry {
  std::size_t index = 0;        ///< entry number from 0, comments and blank lines not counted (shards split by it)
  int line = 0;                 ///< line of the manifest, from 1
  std::string where;            ///< SOURCE:LINE, the start of every message about this entry
  std::string object;           ///< the object file as written in the manifest
  std::string object_path;      ///< the object file, a relative one resolved against the manifest's directory
  std::string name;             ///< --name, or the object file's stem: a plain file name
  std::string map_path;         ///< OUT/<name>.gmap
  std::optional<double> scale;  ///< --scale of the object file's coordinates (> 0)
  GenerateOverrides overrides;  ///< --sigma, --mu, --orientations, --fingers
};

struct BatchManifest {
  std::vector<BatchEntry> entries;
};

/// What a manifest's messages and checks need besides its text.
struct BatchManifestContext {
  std::string source = "manifest";  ///< the manifest's name in messages: SOURCE:LINE
  std::string out_dir;              ///< the maps' directory: an entry's map is out_dir/<name>.gmap
  /// The configuration's options: each entry's are these with its own on top, and must pass
  /// GenerateOptions::validate (e.g. "generate.sigma = 1e-09: must be in [0.002, 0.5] m").
  GenerateOptions defaults;
};

/// A manifest with bad entries: one message per bad entry, in line order, each starting with its
/// SOURCE:LINE. what() is the first, with "(and N more bad entries)" when there are more.
class BatchManifestError : public InputError {
 public:
  explicit BatchManifestError(std::vector<std::string> errors);
  [[nodiscard]] const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::vector<std::string> errors_;
};

/// Parses and checks a whole manifest; relative object paths are resolved against `base_dir` (the
/// manifest's directory; "" leaves them relative). Refused, each naming its line:
/// - an option that is unknown, given twice or without a value;
/// - a value that is not a whole finite number (--scale, --sigma, --mu; --scale must be > 0) or an
///   integer in [1, 100000] (--orientations); options that fail GenerateOptions::validate on top of
///   `context.defaults`;
/// - a map name (--name or the stem) that is empty, "." or "..", longer than 200 bytes, or holds
///   '/', a quote (the manifest has no quoting) or a control character (C0, DEL, C1; NUL included);
///   an object path with a control character;
/// - two entries with one map name (one map would be lost and every rerun would regenerate both):
///   the second names the first.
/// Values are quoted in messages through terminalText. Throws BatchManifestError.
[[nodiscard]] BatchManifest parseBatchManifest(const std::string& text, const std::string& base_dir,
                                               const BatchManifestContext& context = {});

}  // namespace graspmap::generate
