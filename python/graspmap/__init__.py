"""graspmap: graspability maps and the dynamic virtual fixture, from Python (docs/python.md).

The compiled part is graspmap._graspmap (pybind11; links the light C++ libraries only: the map
reader and the fixture runtime). Object frame of the map; metres, seconds, radians; quaternions
are (w, x, y, z) numpy arrays. Arrays returned by Map are read-only.

Object and hand models from files (load_object, load_hand) come from graspmap._models, which links
the heavy libraries (CGAL, PCL, assimp, ...): it is imported on the first call, not by
`import graspmap`.

Typed: _graspmap.pyi and _models.pyi are the extensions' stubs (py.typed marks the package).
"""
from typing import TYPE_CHECKING, Optional, Union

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
    physics_labels as _physics_labels,
    slerp_parameter,
    zone_of,
)

if TYPE_CHECKING:
    import os

    import numpy.typing as npt

    from ._models import Hand, Object

_Path = Union[str, "os.PathLike[str]"]


def physics_labels(map: "Union[Map, _Path]", results: _Path, mu: Optional[float] = None) -> dict:
    """The physics results of `map` (a graspmap.Map or a .gmap path) from `results` (a .gphys file of
    `graspmap physics -o`), one entry per map pose: a dict of read-only numpy arrays `passed` (1 held,
    0 failed, -1 not checked), `failure`, `worst_displacement`, `worst_rotation`, `robustness` (-1 not
    measured), ... (docs/python.md). graspmap.InputError when the results are of another map."""
    path = map.path if isinstance(map, Map) else str(map)
    return _physics_labels(path, str(results), mu)


Map.physics = lambda self, results, mu=None: physics_labels(self, results, mu)
Map.physics.__doc__ = "The physics labels of this map's poses from a .gphys file: graspmap.physics_labels(self, ...)."


def load_object(path: _Path, scale: float = 1.0, spacing: float = 0.003,
                gravity: "Optional[npt.ArrayLike]" = None) -> "Object":
    """Loads a mesh or point cloud file and builds its object model (as `graspmap object info`):
    graspmap.Object with vertices, faces, samples, normals (numpy), centre of mass, volume,
    inscribed cylinder, torque scale, inside() and signed_distance(). Imports graspmap._models."""
    from ._models import load_object as _load_object
    return _load_object(path, scale, spacing, gravity)


def load_hand(path: _Path, extra: Optional[_Path] = None) -> "Hand":
    """Reads a hand: YAML, or URDF with its extra YAML `extra` (default: beside the URDF, its stem +
    .hand.yaml; docs/hand-format.md): graspmap.Hand with its fingers, joint limits, TCP,
    fingertip(finger, q) and fingertip_jacobian(finger, q). Imports graspmap._models."""
    from ._models import load_hand as _load_hand
    return _load_hand(path, extra)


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
    "load_hand",
    "load_object",
    "physics_labels",
    "slerp_parameter",
    "zone_of",
]
