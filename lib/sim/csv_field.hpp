#pragma once
// Private to lib/sim: one CSV field per RFC 4180 (section 2, rules 5-7). The issue-31 branch adds
// graspmap::csvField to lib/core/format.cpp; when both are on main this one goes in its favour.

#include <string>

namespace graspmap::sim::detail {

/// The field quoted, its quotes doubled, when it holds a comma, a quote, a CR or a LF; else as is.
inline std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace graspmap::sim::detail
