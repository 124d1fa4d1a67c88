#pragma once
// A strict RFC 4180 reader for the sim tests (study.csv, study_*.csv, trajectory.csv).

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace graspmap::test {

/// A strict RFC 4180 reader: records of fields, quoted fields with doubled quotes, CRLF or LF line
/// ends; a quote inside an unquoted field or text after a closing quote fails the test.
inline std::vector<std::vector<std::string>> parseCsvStrict(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  std::size_t i = 0;
  bool at_field_start = true;
  while (i < text.size()) {
    const char c = text[i];
    if (at_field_start && c == '"') {
      ++i;
      for (;;) {
        if (i >= text.size()) {
          ADD_FAILURE() << "unterminated quoted field";
          return rows;
        }
        if (text[i] == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += text[i++];
      }
      if (i < text.size() && text[i] != ',' && text[i] != '\n' && text[i] != '\r')
        ADD_FAILURE() << "text after a closing quote at byte " << i;
      at_field_start = false;
      continue;
    }
    if (c == ',') {
      row.push_back(field);
      field.clear();
      at_field_start = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      row.push_back(field);
      rows.push_back(row);
      row.clear();
      field.clear();
      at_field_start = true;
    } else {
      if (c == '"') ADD_FAILURE() << "quote inside an unquoted field at byte " << i;
      field += c;
      at_field_start = false;
    }
    ++i;
  }
  if (!field.empty() || !row.empty()) {
    row.push_back(field);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace graspmap::test
