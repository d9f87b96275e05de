"""Type stubs of mottle's native module (see docs/python.md)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class MottleError(Exception):
    """Any error mottle reports (the message is mottle's own, as the CLI prints it)."""

class ParseError(MottleError):
    """A file's (or scene text's) content is not what its format requires."""

class InvalidValueError(MottleError):
    """A value is out of its allowed range."""

class UsageError(MottleError):
    """A call with wrong arguments (the CLI's exit code 2)."""

class FileError(MottleError):
    """The operating system refused an operation on a file."""

Window = Tuple[int, int, int, int]
PathLike = Union[str, os.PathLike[str]]

class Scene:
    @staticmethod
    def load(path: PathLike) -> Scene: ...
    @staticmethod
    def from_toml(text: str, base_dir: PathLike = ".") -> Scene: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any], base_dir: PathLike = ".") -> Scene: ...
    @staticmethod
    def _from_parts(text: str, name: PathLike, base_dir: PathLike) -> Scene: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str, str, str]]: ...
    @property
    def toml(self) -> str: ...
    @property
    def base_dir(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def replace(self, changes: Optional[Mapping[str, Any]] = None, **kwargs: Any) -> Scene: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def wavelengths(self) -> npt.NDArray[np.float64]: ...
    @property
    def fwhm(self) -> Optional[npt.NDArray[np.float64]]: ...
    @property
    def materials(self) -> List[str]: ...
    @property
    def seed(self) -> int: ...
    @property
    def rays_per_pixel(self) -> int: ...
    @property
    def nodata(self) -> float: ...
    @property
    def sun(self) -> Optional[Tuple[float, float, float]]: ...
    @property
    def inputs(self) -> List[str]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def products(self) -> List[str]: ...
    def pixel_grid(self) -> Optional[Tuple[List[float], List[float]]]: ...
    def render(
        self,
        window: Optional[Window] = None,
        products: Optional[Sequence[str]] = None,
        threads: Optional[int] = None,
    ) -> Dict[str, npt.NDArray[Any]]: ...
    def to_xarray(
        self,
        window: Optional[Window] = None,
        products: Optional[Sequence[str]] = None,
        threads: Optional[int] = None,
    ) -> Any: ...

ArrayLike = Any
#: A texture band of a selection: (image, (lo, hi)) or (image, (lo, hi), band); the image a
#: 2-D array (uint8, uint16, float32 or float64) or a raster file, the bandpass in µm (numbers)
#: or as strings such as "650nm"; band: the 1-based band of a multi-band file.
Texture = Union[
    Tuple[Union[ArrayLike, PathLike], Tuple[Union[float, str], Union[float, str]]],
    Tuple[Union[ArrayLike, PathLike], Tuple[Union[float, str], Union[float, str]], int],
]
CurvesLike = Union["Curves", PathLike, Sequence[PathLike]]

class Curves:
    """N named curves on one wavelength grid (µm), reflectance fractions; immutable."""

    def __init__(
        self,
        wavelengths: ArrayLike,
        values: ArrayLike,
        names: Optional[Sequence[str]] = None,
        scale: Optional[float] = None,
        description: Optional[str] = None,
    ) -> None: ...
    @property
    def wavelengths(self) -> npt.NDArray[np.float64]:
        """Band centres (µm), a read-only view of the Rust buffer."""
    @property
    def values(self) -> npt.NDArray[np.float64]:
        """Curves × bands, a read-only view of the Rust buffer (no copy)."""
    @property
    def names(self) -> List[str]: ...
    @property
    def n_curves(self) -> int: ...
    @property
    def n_bands(self) -> int: ...
    @property
    def sources(self) -> List[str]:
        """The files the curves were read from (as given); empty for arrays and expansions."""
    @property
    def description(self) -> Optional[str]:
        """The metadata line a write stores (an expansion's provenance)."""
    @property
    def notes(self) -> List[str]:
        """Remarks of the reader (bands dropped, units converted, files resampled)."""
    def __len__(self) -> int: ...
    def write(self, path: PathLike, description: Optional[str] = None) -> None:
        """Write as .csv, .sli (+ .hdr) or .ems (+ .ems.provenance.txt), by extension."""
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

def read_curves(
    path: Union[PathLike, Sequence[PathLike]],
    scale: Optional[float] = None,
    wavelengths: Optional[PathLike] = None,
) -> Curves: ...
def expand(
    curves: CurvesLike,
    count: int,
    seed: int = 1995,
    clip: str = "zero",
    model: str = "gaussian",
    decimals: Optional[int] = 7,
    scale: Optional[float] = None,
) -> Curves: ...
def stats(
    family: CurvesLike,
    against: Optional[Union[CurvesLike, Sequence[Union[Curves, PathLike]]]] = None,
    scale: Optional[float] = None,
) -> Dict[str, Any]: ...
def select(
    family: CurvesLike,
    textures: Optional[Sequence[Texture]] = None,
    *,
    size: Optional[Tuple[int, int]] = None,
    seed: int = 0,
    material: Optional[Union[str, int]] = None,
    scale: Optional[float] = None,
) -> npt.NDArray[Union[np.uint16, np.uint32]]: ...
def select_cube(
    family: CurvesLike,
    textures: Optional[Sequence[Texture]] = None,
    *,
    size: Optional[Tuple[int, int]] = None,
    seed: int = 0,
    material: Optional[Union[str, int]] = None,
    scale: Optional[float] = None,
) -> npt.NDArray[np.float32]: ...
