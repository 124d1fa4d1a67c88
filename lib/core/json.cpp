#include "graspmap/core/json.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "graspmap/core/format.hpp"

namespace graspmap::json {

std::string quote(const std::string& text) {
  // JSON text is UTF-8 (RFC 8259): a byte that does not start a well-formed sequence becomes
  // U+FFFD, so that a name read from a file never makes the document invalid.
  std::string s;
  s.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8SequenceAt(text, i);
    if (n == 0) {
      s += "\xEF\xBF\xBD";
      ++i;
    } else {
      s.append(text, i, n);
      i += n;
    }
  }
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

std::string Value::dump(int indent) const {
  std::string out;
  write(out, indent, 0);
  return out;
}

namespace {
void newline(std::string& out, int indent, int depth) {
  if (indent < 0) return;
  out += '\n';
  out.append(static_cast<std::size_t>(indent * depth), ' ');
}
}  // namespace

void Value::write(std::string& out, int indent, int depth) const {
  if (std::holds_alternative<std::nullptr_t>(v_)) {
    out += "null";
  } else if (const auto* b = std::get_if<bool>(&v_)) {
    out += *b ? "true" : "false";
  } else if (const auto* i = std::get_if<std::int64_t>(&v_)) {
    out += std::to_string(*i);
  } else if (const auto* d = std::get_if<double>(&v_)) {
    if (!std::isfinite(*d)) {
      out += "null";
    } else {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", *d);
      // Shortest representation that round-trips.
      for (int prec = 1; prec <= 17; ++prec) {
        char tmp[40];
        std::snprintf(tmp, sizeof tmp, "%.*g", prec, *d);
        if (std::strtod(tmp, nullptr) == *d) {
          std::snprintf(buf, sizeof buf, "%s", tmp);
          break;
        }
      }
      out += buf;
    }
  } else if (const auto* s = std::get_if<std::string>(&v_)) {
    out += quote(*s);
  } else if (const auto* a = std::get_if<std::shared_ptr<Array>>(&v_)) {
    const Array& arr = **a;
    if (arr.empty()) {
      out += "[]";
      return;
    }
    // Arrays of scalars stay on one line (vectors, histograms).
    bool scalars = true;
    for (const Value& e : arr) {
      if (std::holds_alternative<std::shared_ptr<Array>>(e.v_) ||
          std::holds_alternative<std::shared_ptr<Object>>(e.v_)) {
        scalars = false;
      }
    }
    out += '[';
    for (std::size_t k = 0; k < arr.size(); ++k) {
      if (k) out += scalars || indent < 0 ? ", " : ",";
      if (!scalars) newline(out, indent, depth + 1);
      arr[k].write(out, indent, depth + 1);
    }
    if (!scalars) newline(out, indent, depth);
    out += ']';
  } else if (const auto* o = std::get_if<std::shared_ptr<Object>>(&v_)) {
    const Object& obj = **o;
    if (obj.empty()) {
      out += "{}";
      return;
    }
    out += '{';
    for (std::size_t k = 0; k < obj.size(); ++k) {
      if (k) out += ',';
      newline(out, indent, depth + 1);
      out += quote(obj[k].first);
      out += indent < 0 ? ":" : ": ";
      obj[k].second.write(out, indent, depth + 1);
    }
    newline(out, indent, depth);
    out += '}';
  }
}

}  // namespace graspmap::json
