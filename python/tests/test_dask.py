"""mottle.dask on a LocalCluster of two worker processes: bit-for-bit the single-process render."""

import os

import numpy as np
import pytest

pytest.importorskip("dask.distributed")
xr = pytest.importorskip("xarray")

import mottle
import mottle.dask
from dask.distributed import Client, LocalCluster


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as c:
            yield c


def test_tile_windows_cover_the_image_once():
    tiles = list(mottle.dask.tile_windows(45, 38, (16, 20)))
    cover = np.zeros((38, 45), int)
    for _, _, (col, row, w, h) in tiles:
        cover[row : row + h, col : col + w] += 1
    assert (cover == 1).all() and len(tiles) == 3 * 3
    with pytest.raises(ValueError, match="at least 1 pixel"):
        list(mottle.dask.tile_windows(4, 4, (0, 4)))


def test_distributed_render_equals_the_single_process_render(client, small_scene, small_render):
    ds = mottle.dask.render(small_scene, chunks=(16, 20))
    assert ds.reflectance.data.chunks == ((16, 16, 6), (20, 20, 5), (199,))
    assert sorted(ds.data_vars) == sorted(small_render)
    got = ds.compute()
    for name, want in small_render.items():
        a = got[name].values
        assert a.dtype == want.dtype and a.tobytes() == want.tobytes(), name
    assert np.array_equal(got.wavelength.values, small_scene.wavelengths)


def test_to_zarr_writes_the_same_cube(client, small_scene, small_render, tmp_path):
    store = tmp_path / "scene.zarr"
    mottle.dask.to_zarr(small_scene, store, chunks=(16, 16), products=["reflectance", "mask"])
    back = xr.open_zarr(store)
    assert back.reflectance.values.tobytes() == small_render["reflectance"].tobytes()
    assert back.mask.values.tobytes() == small_render["mask"].tobytes()
    assert back.attrs["seed"] == small_scene.seed


def test_unknown_product_is_refused(small_scene):
    with pytest.raises(ValueError, match="no product 'albedo'"):
        mottle.dask.render(small_scene, products=["albedo"])


def test_to_envi_writes_the_files_of_mottle_render(client, small_scene, demo_path, mottle_bin, tmp_path):
    import subprocess

    from conftest import SMALL

    sets = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]
    cli = tmp_path / "cli"
    subprocess.run([str(mottle_bin), "render", str(demo_path), "-o", str(cli), "--quiet", *sets], check=True)
    out = tmp_path / "dask"
    written = mottle.dask.to_envi(small_scene, out, chunks=(16, 20))
    names = ["reflectance.bil", "shaded.bil", "radiance.bil", "abundance.bil", "shadow.img", "temperature.img",
             "object-id.img", "curve-index.img", "mask.img"]
    assert sorted(p.name for p in out.iterdir()) == sorted(names + [n.rsplit(".", 1)[0] + ".hdr" for n in names])
    assert len(written) == 18
    for f in out.iterdir():
        assert f.read_bytes() == (cli / f.name).read_bytes(), f.name
    with pytest.raises(FileExistsError, match="force=True"):
        mottle.dask.to_envi(small_scene, out, chunks=(16, 20))
    again = mottle.dask.to_envi(small_scene.replace({"render.seed": 3}), out, chunks=(38, 45), products=["mask"], force=True)
    assert [os.path.basename(p) for p in again] == ["mask.img", "mask.hdr"]


@pytest.mark.parametrize("stage", [("noise", "{ nedl = 0.001 }", {"nedl": 0.001}), ("psf", "{ fwhm = 1.5 }", {"fwhm": 1.5})])
def test_to_envi_with_a_sensor_stage_writes_the_ideal_cubes(client, small_scene, demo_path, mottle_bin, tmp_path, stage):
    import subprocess

    from conftest import SMALL

    sets = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]
    cli = tmp_path / "cli"
    key, text, value = stage
    subprocess.run([str(mottle_bin), "render", str(demo_path), "-o", str(cli), "--quiet", *sets, "--set", f"sensor.{key}={text}"], check=True)
    noisy = small_scene.replace({f"sensor.{key}": value})
    out = tmp_path / "dask"
    written = mottle.dask.to_envi(noisy, out, chunks=(16, 20), products=["reflectance", "radiance", "mask"])
    names = ["reflectance-ideal.bil", "radiance-ideal.bil", "mask.img"]
    assert [os.path.basename(p) for p in written] == [n for d in names for n in (d, d.rsplit(".", 1)[0] + ".hdr")]
    for f in out.iterdir():
        assert f.read_bytes() == (cli / f.name).read_bytes(), f.name
    # The sensed cube differs from the ideal one the arrays hold.
    assert (cli / "radiance.bil").read_bytes() != (cli / "radiance-ideal.bil").read_bytes()


def test_to_envi_refuses_an_interleave_it_does_not_write(small_scene, tmp_path):
    bsq = small_scene.replace({"output.interleave": "bsq"})
    with pytest.raises(ValueError, match=r'to_envi writes reflectance.bil \(BIL order\), but this scene\'s \[output\] gives reflectance.bsq'):
        mottle.dask.to_envi(bsq, tmp_path / "out", chunks=(16, 20))
    # Refused before any tile was rendered: no data file, no temporary file.
    assert not any(p.suffix in (".bil", ".bsq", ".tmp") for p in (tmp_path / "out").iterdir())
