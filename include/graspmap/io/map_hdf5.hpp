#pragma once
/// A map as an HDF5 file (layout: docs/hdf5.md), built in memory. In graspmap::io (libhdf5
/// private), not in the light map tools.

#include <string>

#include "graspmap/map/map_file.hpp"

namespace graspmap::io {

/// The whole file's bytes; write them with writeFileAtomic / AtomicFileSet.
[[nodiscard]] std::string mapHdf5(const map::GraspMap& m);

}  // namespace graspmap::io
