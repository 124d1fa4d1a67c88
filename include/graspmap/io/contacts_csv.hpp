#pragma once
/// Contact files: a header line, then one contact per line `x,y,z,nx,ny,nz` (outward normals,
/// object frame, metres). Errors name the file, the line and the problem.

#include <string>
#include <vector>

#include "graspmap/grasp/wrench.hpp"

namespace graspmap::io {

[[nodiscard]] std::vector<grasp::Contact> parseContactsCsv(const std::string& text, const std::string& source);
[[nodiscard]] std::vector<grasp::Contact> readContactsCsv(const std::string& path);

}  // namespace graspmap::io
