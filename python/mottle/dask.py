"""Scenes rendered as tiles on Dask: one task per tile, each calling ``Scene.render(window=...)``.

A pixel depends on (seed, pixel, sample) only, so tiles rendered on any workers, in any order,
put together are the single-process render bit for bit. The scene travels to the workers as its
TOML text, name and base folder (how a ``mottle.Scene`` pickles), never as a native object; its
input files are read by each worker at their resolved paths, so every worker must see them there
(one machine, or a shared file system as on a Slurm cluster).

>>> from dask.distributed import Client
>>> import mottle, mottle.dask
>>> client = Client()                                   # or a dask-jobqueue SLURMCluster
>>> ds = mottle.dask.render(mottle.Scene.load("demo/demo.toml"), chunks=(256, 256))
>>> ds.reflectance.sel(wavelength=0.65, method="nearest").compute()
"""

from __future__ import annotations

import functools
import operator
import os
import shutil
import tempfile
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from ._mottle import Scene
from ._xarray import CLASSES, CUBES, dataset

__all__ = ["render", "to_envi", "to_zarr", "tile_windows"]

#: numpy dtype of each product.
DTYPES = {
    "reflectance": np.float32,
    "shaded": np.float32,
    "curve_index": np.uint16,
    "mask": np.uint8,
    "material": np.uint16,
    "hits": np.uint32,
    "radiance": np.float32,
    "abundance": np.float32,
    "shadow": np.float32,
    "temperature": np.float32,
    "object_id": np.uint32,
}


def tile_windows(width: int, height: int, chunks: Tuple[int, int]):
    """The tiles of a ``width`` × ``height`` image, ``chunks = (rows, cols)`` each (the last row
    and column of tiles may be smaller): yields ``(i, j, (col, row, w, h))``."""
    th, tw = (int(c) for c in chunks)
    if th < 1 or tw < 1:
        raise ValueError(f"chunks {chunks}: expected two tile sizes of at least 1 pixel (rows, cols)")
    for i, row in enumerate(range(0, height, th)):
        for j, col in enumerate(range(0, width, tw)):
            yield i, j, (col, row, min(tw, width - col), min(th, height - row))


@functools.lru_cache(maxsize=4)
def _worker_scene(text: str, name: str, base_dir: str) -> Scene:
    # One load (files read, BVH built) per worker process and scene, not one per tile.
    return Scene._from_parts(text, name, base_dir)


def _render_tile(parts: Tuple[str, str, str], window, products, threads) -> Dict[str, np.ndarray]:
    return _worker_scene(*parts).render(window=window, products=list(products), threads=threads)


def _scene_parts(scene: Scene) -> Tuple[str, str, str]:
    _, (text, name, base_dir) = scene.__reduce__()
    return str(text), str(name), str(base_dir)


def render(
    scene: Scene,
    chunks: Tuple[int, int] = (512, 512),
    products: Optional[Sequence[str]] = None,
    threads: Optional[int] = 1,
):
    """``scene`` as an ``xarray.Dataset`` of lazy Dask arrays, one task per tile of ``chunks =
    (rows, cols)`` pixels (all bands in each chunk). ``products`` picks among the arrays the
    scene has (``scene.products``: ``reflectance``, ``shaded`` with a sun, ``radiance`` with
    radiometry, the truths, ``curve_index``, ``mask``, ``material``, ``hits``; default: all). ``threads`` is each task's render threads: 1 by default, as Dask runs a
    task on each of its worker threads."""
    import dask
    import dask.array as da
    from dask.highlevelgraph import HighLevelGraph

    names = list(scene.products)
    if products is not None:
        unknown = [p for p in products if p not in names]
        if unknown:
            raise ValueError(f"products: no product {unknown[0]!r} for this scene: expected some of {names}")
        names = [p for p in names if p in products]
    parts = _scene_parts(scene)
    classes = len(scene.materials) + 1
    bands = len(scene.wavelengths)
    width, height = scene.width, scene.height
    token = dask.base.tokenize(parts, chunks, names, threads)
    # The graph by hand: one render task a tile, and one `getitem` a product and tile that
    # takes its array out of the tile's dict (1 + products tasks a tile) — not the
    # from_delayed and two concatenate layers of aliases, which tripled the tasks and with them
    # the scheduling overhead per tile.
    tiles = list(tile_windows(width, height, chunks))
    render_name = f"mottle-tile-{token}"
    graph = {render_name: {(render_name, i, j): (_render_tile, parts, win, tuple(names), threads) for i, j, win in tiles}}
    deps = {render_name: set()}
    for p in names:
        key = f"mottle-{p.replace('_', '-')}-{token}"
        band = (0,) if p in CUBES or p in CLASSES else ()
        graph[key] = {(key, i, j) + band: (operator.getitem, (render_name, i, j), p) for i, j, _ in tiles}
        deps[key] = {render_name}
    hlg = HighLevelGraph(graph, deps)
    rows = tuple(win[3] for _, j, win in tiles if j == 0)
    cols = tuple(win[2] for i, _, win in tiles if i == 0)
    arrays = {}
    for p in names:
        key = f"mottle-{p.replace('_', '-')}-{token}"
        shape_chunks = (rows, cols, (bands,)) if p in CUBES else (rows, cols, (classes,)) if p in CLASSES else (rows, cols)
        arrays[p] = da.Array(hlg, key, shape_chunks, dtype=DTYPES[p])
    return dataset(scene, arrays, (0, 0, width, height))


def to_zarr(
    scene: Scene,
    store: Any,
    chunks: Tuple[int, int] = (512, 512),
    products: Optional[Sequence[str]] = None,
    threads: Optional[int] = 1,
    compute: bool = True,
    **to_zarr_kwargs: Any,
):
    """Render ``scene`` tile by tile straight into a Zarr store: each task writes its own chunk
    (the Dask chunks are the Zarr chunks), so the workers write in parallel without locks and
    no process holds the whole cube. Returns what ``xarray.Dataset.to_zarr`` returns."""
    ds = render(scene, chunks=chunks, products=products, threads=threads)
    to_zarr_kwargs.setdefault("mode", "w")
    return ds.to_zarr(store, compute=compute, **to_zarr_kwargs)


#: The ENVI files of ``to_envi``: product → (data file, layout on disk, little-endian dtype).
#: The cubes are BIL (row, band, column), the one-band images row-major, as ``mottle render``
#: writes them.
ENVI_FILES = {
    "reflectance": ("reflectance.bil", "bil", "<f4"),
    "shaded": ("shaded.bil", "bil", "<f4"),
    "radiance": ("radiance.bil", "bil", "<f4"),
    "abundance": ("abundance.bil", "bil", "<f4"),
    "shadow": ("shadow.img", "plane", "<f4"),
    "temperature": ("temperature.img", "plane", "<f4"),
    "object_id": ("object-id.img", "plane", "<u2"),
    "curve_index": ("curve-index.img", "plane", "<u2"),
    "mask": ("mask.img", "plane", "<u1"),
}


def _data_file(product: str, headers: Mapping[str, str]) -> str:
    """The file ``product``'s arrays are: with a sensor stage (PSF, noise or DN) the arrays are
    the ideal cubes, which ``mottle render`` writes as ``NAME-ideal`` beside the sensed ones."""
    name = ENVI_FILES[product][0]
    stem, ext = os.path.splitext(name)
    ideal = f"{stem}-ideal{ext}"
    if ideal in headers:
        return ideal
    if name in headers:
        return name
    found = sorted(h for h in headers if h.startswith(stem))
    raise ValueError(
        f"to_envi writes {name} ({ENVI_FILES[product][1].upper()} order), but this scene's "
        f"[output] gives {', '.join(found) or 'no such file'}: set [output] interleave = \"bil\" "
        "for to_envi, or render the scene with the CLI"
    )


def _header_name(data_file: str) -> str:
    return os.path.splitext(data_file)[0] + ".hdr"


def _mode() -> int:
    """Permissions of a new file under the process's umask (mkstemp makes them 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _envi_map(path: str, layout: str, dtype: str, width: int, height: int, bands: int):
    """The data file at ``path`` as an array in its layout on disk (``bands`` of a BIL cube)."""
    shape = (height, bands, width) if layout == "bil" else (height, width)
    return np.memmap(path, dtype=dtype, mode="r+", shape=shape)


def _write_tile(parts, window, products, threads, files, width, height, bands) -> int:
    """Render one tile on a worker and write it into its region of each preallocated file."""
    out = _render_tile(parts, window, products, threads)
    col, row, w, h = window
    for p, (path, layout, dtype) in files.items():
        m = _envi_map(path, layout, dtype, width, height, bands[p])
        if layout == "bil":
            m[row : row + h, :, col : col + w] = out[p].transpose(0, 2, 1)
        else:
            m[row : row + h, col : col + w] = out[p]
        m.flush()
        del m
    return w * h


def to_envi(
    scene: Scene,
    out_dir: Any,
    chunks: Tuple[int, int] = (512, 512),
    products: Optional[Sequence[str]] = None,
    threads: Optional[int] = 1,
    force: bool = False,
):
    """Render ``scene`` tile by tile into the ENVI files of ``mottle render`` in ``out_dir``:
    ``reflectance.bil``, ``shaded.bil`` (scenes with a sun), ``radiance.bil`` (with
    radiometry), the truth files ``abundance.bil``, ``shadow.img``, ``temperature.img`` and
    ``object-id.img`` the scene keeps, ``curve-index.img``, ``mask.img`` and their headers, bit
    for bit the CLI's files. With a sensor stage (PSF, noise or DN) the cubes are the ideal
    ones, ``reflectance-ideal.bil`` and so on (a PSF needs each tile's neighbours). The data files are preallocated at their
    full size under temporary names; each task renders its tile and writes it into its region
    of them (disjoint regions: no locks), so no process holds the whole cube. When every tile
    is written the data files are renamed onto their names, then the headers are written, so a
    failed run leaves no file under a final name. Every worker must see ``out_dir`` (one
    machine, or a shared file system). ``products`` picks among them (default: all the
    scene has); an existing output is refused unless ``force``. Returns the paths written."""
    import dask

    names = [p for p in scene.products if p in ENVI_FILES]
    if products is not None:
        unknown = [p for p in products if p not in names]
        if unknown:
            raise ValueError(f"products: no ENVI product {unknown[0]!r} for this scene: expected some of {names}")
        names = [p for p in names if p in products]
    out_dir = os.path.abspath(os.fspath(out_dir))
    os.makedirs(out_dir, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix=".mottle-headers-", dir=out_dir)
    try:
        headers = dict(scene._envi_headers(scratch))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    data_files = {p: _data_file(p, headers) for p in names}
    finals = {p: os.path.join(out_dir, data_files[p]) for p in names}
    if not force:
        for p in names:
            for f in (finals[p], _header_name(finals[p])):
                if os.path.exists(f):
                    raise FileExistsError(f"{f} exists: pass force=True to replace the outputs of an earlier render")
    width, height = scene.width, scene.height
    bands = {p: len(scene.materials) + 1 if p == "abundance" else len(scene.wavelengths) for p in names}
    files = {}
    try:
        for p in names:
            _, layout, dtype = ENVI_FILES[p]
            fd, tmp = tempfile.mkstemp(prefix=f".{data_files[p]}.", suffix=".tmp", dir=out_dir)
            per_pixel = bands[p] if layout == "bil" else 1
            os.ftruncate(fd, width * height * per_pixel * np.dtype(dtype).itemsize)
            os.fchmod(fd, _mode())
            os.close(fd)
            files[p] = (tmp, layout, dtype)
        parts = _scene_parts(scene)
        tile = dask.delayed(_write_tile, pure=False)
        tasks = [
            tile(parts, win, tuple(names), threads, files, width, height, bands)
            for _, _, win in tile_windows(width, height, chunks)
        ]
        written = sum(dask.compute(*tasks))
        assert written == width * height, (written, width, height)
        for p in names:  # data first, then headers: a header never points at missing data
            os.replace(files[p][0], finals[p])
        for p in names:
            hdr = _header_name(finals[p])
            fd, tmp = tempfile.mkstemp(prefix=".hdr.", suffix=".tmp", dir=out_dir)
            os.fchmod(fd, _mode())
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
                f.write(headers[data_files[p]])
            os.replace(tmp, hdr)
    finally:
        for tmp, _, _ in files.values():
            if os.path.exists(tmp):
                os.remove(tmp)
    return [f for p in names for f in (finals[p], _header_name(finals[p]))]
