#pragma once
/// Comma-separated numbers from the command line or a text field ("0.1,0,-2.5e-3"), one parser for
/// every vector, quaternion and pose option. Each item is a whole number text (std::stod syntax,
/// surrounding blanks allowed): "0.3x", "0.3 4", "" and a trailing comma are refused.

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace graspmap {

/// Exactly `count` finite numbers; otherwise InputError "FIELD = 'TEXT': ..." naming the item that
/// is not a number, or `expected` (the form, e.g. "expected three comma-separated numbers x,y,z")
/// when the count is wrong, or "values must be finite".
[[nodiscard]] std::vector<double> parseNumberList(const std::string& text, const std::string& field, std::size_t count,
                                                  const std::string& expected);

/// "x,y,z".
[[nodiscard]] Eigen::Vector3d parseVec3(const std::string& text, const std::string& field);

/// "qw,qx,qy,qz" (Eigen's order), normalised; refused when its norm is off 1 by more than `tolerance`.
[[nodiscard]] Eigen::Quaterniond parseUnitQuaternion(const std::string& text, const std::string& field,
                                                     double tolerance = 1e-3);

/// "x,y,z,qw,qx,qy,qz": translation (m) and rotation of a frame; the quaternion is normalised
/// (any non-zero norm), refused when zero.
[[nodiscard]] Eigen::Isometry3d parsePose(const std::string& text, const std::string& field);

}  // namespace graspmap
