#pragma once
/// Arms from URDF files (liburdfdom): the chain of joints from a base link to a flange link.

#include <string>

#include "graspmap/arm/arm.hpp"

namespace graspmap::io {

struct UrdfChainOptions {
  std::string base_link;    ///< empty: the URDF's root link
  std::string flange_link;  ///< empty: the end of the only unbranched chain from the base
};

/// Parses URDF text. Errors (InputError) name `source`: malformed XML or URDF (urdfdom's own
/// message), an unknown link, no chain from base to flange, a branching tree without
/// flange_link, floating or planar joints in the chain, a revolute or prismatic joint without
/// limits. Continuous joints get [-pi, pi] for sampling and stay unlimited for IK.
[[nodiscard]] arm::Arm parseArmUrdf(const std::string& text, const std::string& source,
                                    const UrdfChainOptions& options = {});
[[nodiscard]] arm::Arm loadArmUrdf(const std::string& path, const UrdfChainOptions& options = {});

}  // namespace graspmap::io
