"""mottle: synthetic hyperspectral remote-sensing scenes, rendered into numpy arrays.

A thin Python layer over the mottle library (the same code as the ``mottle`` command line):

>>> import mottle
>>> scene = mottle.Scene.load("demo/demo.toml").replace({"render.seed": 7})
>>> out = scene.render(window=(0, 0, 64, 64))
>>> out["reflectance"].shape        # (rows, columns, bands), float32
(64, 64, 199)

Curve families: ``mottle.read_curves``, ``mottle.Curves``, ``mottle.expand``, ``mottle.stats``;
per-pixel selection: ``mottle.select`` and ``mottle.select_cube`` (see docs/python.md).

``mottle.dask.render`` renders a scene as tiles on a Dask cluster (see docs/python.md).
"""

from ._mottle import (
    Curves,
    FileError,
    InvalidValueError,
    MottleError,
    ParseError,
    Scene,
    UsageError,
    __version__,
    expand,
    read_curves,
    select,
    select_cube,
    stats,
)
from ._xarray import scene_to_xarray

__all__ = [
    "Curves",
    "FileError",
    "InvalidValueError",
    "MottleError",
    "ParseError",
    "Scene",
    "UsageError",
    "__version__",
    "expand",
    "read_curves",
    "scene_to_xarray",
    "select",
    "select_cube",
    "stats",
]
