#pragma once
/// Hand descriptions in YAML (format: docs/hand-format.md). Unknown keys, missing fields and
/// out-of-range values are errors that name the file, the field path and the line.

#include <string>

#include "graspmap/hand/hand_model.hpp"

namespace graspmap::io {

/// Parses a hand description held in memory; `source` names it in error messages.
[[nodiscard]] hand::HandModel parseHandYaml(const std::string& text, const std::string& source);
[[nodiscard]] hand::HandModel loadHandYaml(const std::string& path);

/// URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll).
[[nodiscard]] Eigen::Matrix3d rpyToMatrix(double roll, double pitch, double yaw);

}  // namespace graspmap::io
