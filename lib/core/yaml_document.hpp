#pragma once
// Private to the libraries that read YAML (io's hand, replay and scene parsers, generate's
// configuration; both link yaml-cpp): one document per file.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "graspmap/core/error.hpp"

namespace graspmap::detail {

/// The one YAML document of `text` (a null node when it holds none). yaml-cpp's Load reads the first
/// document and ignores the rest, so a file with a second document after `---` or `...` would run
/// with the first one's values: refused. InputError "source:line: ..." for a syntax error.
inline YAML::Node loadSingleDocument(const std::string& text, const std::string& source) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (docs.size() > 1)
    throw InputError(source + ":" + std::to_string(docs[1].Mark().line + 1) +
                     ": a second YAML document (after '---' or '...'): " + "the file must hold one");
  return docs.empty() ? YAML::Node() : docs[0];
}

}  // namespace graspmap::detail
