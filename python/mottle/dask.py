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
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from ._mottle import Scene
from ._xarray import CUBES, dataset

__all__ = ["render", "to_zarr", "tile_windows"]

#: numpy dtype of each product.
DTYPES = {
    "reflectance": np.float32,
    "shaded": np.float32,
    "curve_index": np.uint16,
    "mask": np.uint8,
    "material": np.uint16,
    "hits": np.uint32,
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
    (rows, cols)`` pixels (all bands in each chunk). ``products`` picks among ``reflectance``,
    ``shaded`` (scenes with a sun), ``curve_index``, ``mask``, ``material``, ``hits`` (default:
    all the scene has). ``threads`` is each task's render threads: 1 by default, as Dask runs a
    task on each of its worker threads."""
    import dask
    import dask.array as da

    names = [p for p in DTYPES if p != "shaded" or scene.sun is not None]
    if products is not None:
        unknown = [p for p in products if p not in names]
        if unknown:
            raise ValueError(f"products: no product {unknown[0]!r} for this scene: expected some of {names}")
        names = [p for p in names if p in products]
    parts = _scene_parts(scene)
    bands = len(scene.wavelengths)
    width, height = scene.width, scene.height
    token = dask.base.tokenize(parts, chunks, names, threads)
    tile = dask.delayed(_render_tile, pure=True)
    blocks: Dict[str, list] = {p: [] for p in names}
    for i, j, win in tile_windows(width, height, chunks):
        t = tile(parts, win, tuple(names), threads, dask_key_name=f"mottle-tile-{token}-{i}-{j}")
        for p in names:
            if j == 0:
                blocks[p].append([])
            shape = (win[3], win[2], bands) if p in CUBES else (win[3], win[2])
            blocks[p][i].append(da.from_delayed(t[p], shape=shape, dtype=DTYPES[p]))
    # Rows of tiles joined along columns (axis 1), then the rows along axis 0 (the band axis of
    # the cubes stays whole).
    arrays = {p: da.concatenate([da.concatenate(r, axis=1) for r in blocks[p]], axis=0) for p in names}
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
