"""mottle: synthetic hyperspectral remote-sensing scenes, rendered into numpy arrays.

A thin Python layer over the mottle library (the same code as the ``mottle`` command line):

>>> import mottle
>>> scene = mottle.Scene.load("demo/demo.toml").replace({"render.seed": 7})
>>> out = scene.render(window=(0, 0, 64, 64))
>>> out["reflectance"].shape        # (rows, columns, bands), float32
(64, 64, 199)

``mottle.dask.render`` renders a scene as tiles on a Dask cluster (see docs/python.md).
"""

from ._mottle import (
    FileError,
    InvalidValueError,
    MottleError,
    ParseError,
    Scene,
    UsageError,
    __version__,
)
from ._xarray import scene_to_xarray

__all__ = [
    "FileError",
    "InvalidValueError",
    "MottleError",
    "ParseError",
    "Scene",
    "UsageError",
    "__version__",
    "scene_to_xarray",
]
