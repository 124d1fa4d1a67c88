#pragma once
/// Replay scripts (YAML) and replay outputs: trajectory CSV and an SVG plot.

#include <string>
#include <vector>

#include "graspmap/sim/script.hpp"

namespace graspmap::io {

/// Strict keys; errors name the file, the line and the field.
[[nodiscard]] sim::ReplayScript parseReplayScript(const std::string& text, const std::string& source);

/// Header `t,x,y,z,qw,qx,qy,qz,zone,alpha,vux,vuy,vuz,vrx,vry,vrz,target,lambda`, one row per step.
void writeTrajectoryCsv(const std::vector<sim::StepRecord>& trace, const std::string& path);

/// Top view of the path with the zones around p_cm and the target, alpha and the distance to
/// p_cm over time.
void writeTrajectorySvg(const std::vector<sim::StepRecord>& trace, const Eigen::Vector3d& p_cm,
                        const fixture::FixtureConfig& zones, const Eigen::Vector3d* target, const std::string& path);

}  // namespace graspmap::io
