#include "graspmap/io/contacts_csv.hpp"

#include <cmath>
#include <sstream>

#include "graspmap/core/error.hpp"
#include "graspmap/core/files.hpp"

namespace graspmap::io {

std::vector<grasp::Contact> parseContactsCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  std::vector<grasp::Contact> out;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (!header) {  // the first non-empty line is the header, and a header is not numbers
      header = true;
      const std::size_t b = line.find_first_not_of(" \t");
      const char c0 = line[b];
      if ((c0 >= '0' && c0 <= '9') || c0 == '-' || c0 == '+' || c0 == '.') {
        throw InputError(source + ":" + std::to_string(lineno) +
                         ": the first line is data, not a header: the file starts "
                         "with the header line x,y,z,nx,ny,nz");
      }
      continue;
    }
    std::vector<double> v;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      std::size_t used = 0;
      double d = 0.0;
      try {
        d = std::stod(cell, &used);
      } catch (const std::exception&) {
        throw InputError(source + ":" + std::to_string(lineno) + ": '" + cell + "' is not a number");
      }
      if (cell.find_first_not_of(" \t", used) != std::string::npos) {
        throw InputError(source + ":" + std::to_string(lineno) + ": '" + cell + "' is not a number");
      }
      if (!std::isfinite(d)) throw InputError(source + ":" + std::to_string(lineno) + ": non-finite value '" + cell + "'");
      v.push_back(d);
    }
    if (v.size() != 6) {
      throw InputError(source + ":" + std::to_string(lineno) + ": expected 6 values x,y,z,nx,ny,nz, got " +
                       std::to_string(v.size()));
    }
    grasp::Contact c{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
    if (c.normal.norm() < 1e-12) throw InputError(source + ":" + std::to_string(lineno) + ": zero normal");
    c.normal.normalize();
    out.push_back(c);
  }
  if (!header) throw InputError(source + ": empty contact file (expected a header line, then x,y,z,nx,ny,nz lines)");
  if (out.empty()) throw InputError(source + ": no contacts after the header line");
  return out;
}

std::vector<grasp::Contact> readContactsCsv(const std::string& path) {
  return parseContactsCsv(readFile(path, std::size_t{64} << 20), path);
}

}  // namespace graspmap::io
