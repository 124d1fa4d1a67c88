"""graspmap: graspability maps and the dynamic virtual fixture, from Python (docs/python.md).

The compiled part is graspmap._graspmap (pybind11; links the light C++ libraries only: the map
reader and the fixture runtime). Object frame of the map; metres, seconds, radians; quaternions
are (w, x, y, z) numpy arrays. Arrays returned by Map are read-only.
"""
from ._graspmap import (
    FORMAT_VERSION,
    FixtureConfig,
    HandRecord,
    InputError,
    Map,
    MapperOutput,
    ObjectRecord,
    Target,
    TargetSelector,
    VelocityMapper,
    Zone,
    __version__,
    blend_alpha,
    defaults_from_map,
    slerp_parameter,
    zone_of,
)

__all__ = [
    "FORMAT_VERSION",
    "FixtureConfig",
    "HandRecord",
    "InputError",
    "Map",
    "MapperOutput",
    "ObjectRecord",
    "Target",
    "TargetSelector",
    "VelocityMapper",
    "Zone",
    "__version__",
    "blend_alpha",
    "defaults_from_map",
    "slerp_parameter",
    "zone_of",
]
