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
