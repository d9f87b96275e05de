"""mottle.Scene: loading, overrides, rendering into numpy, equality with the CLI's files."""

import pickle
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import mottle
from conftest import SMALL


def same_bits(a, b) -> bool:
    """Equal bit for bit (nodata and -0.0 included)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_render_products_shapes_and_types(small_scene, small_render):
    out = small_render
    b = len(small_scene.wavelengths)
    assert b == 199 and small_scene.materials[0] == "terrain"
    assert out["reflectance"].shape == (38, 45, b) and out["reflectance"].dtype == np.float32
    assert out["shaded"].shape == (38, 45, b)
    assert out["mask"].dtype == np.uint8 and out["curve_index"].dtype == np.uint16
    assert out["material"].dtype == np.uint16 and out["hits"].dtype == np.uint32
    hit = out["mask"] == 1
    assert hit.any() and (out["hits"][hit] > 0).all() and (out["hits"][~hit] == 0).all()
    assert (out["reflectance"][~hit] == small_scene.nodata).all()
    refl = out["reflectance"][hit]
    assert (refl >= 0).all() and (refl <= 1).all()
    # Material codes index the scene's material list (0 = none).
    assert out["material"].max() <= len(small_scene.materials)


def test_arrays_are_the_rust_buffers_without_a_copy(small_render):
    for name, a in small_render.items():
        assert not a.flags.owndata, name
        base = a.base
        while isinstance(base, np.ndarray):
            base = base.base
        # rust-numpy's owner of a Vec handed over by IntoPyArray.
        assert type(base).__name__ == "PySliceContainer", (name, type(base))
        assert a.flags.c_contiguous and a.flags.writeable


def test_byte_identical_to_the_cli(tmp_path, demo_path, small_scene, small_render, mottle_bin):
    sets = [a for k, v in SMALL.items() for a in ("--set", f"{k}={v}")]
    subprocess.run(
        [str(mottle_bin), "render", str(demo_path), "-o", str(tmp_path / "out"), "--quiet", *sets],
        check=True,
    )
    out = tmp_path / "out"
    # BIL on disk is (row, band, column); the arrays are (row, column, band).
    for cube in ("reflectance", "shaded", "radiance", "abundance"):
        disk = (out / f"{cube}.bil").read_bytes()
        assert np.ascontiguousarray(small_render[cube].transpose(0, 2, 1)).tobytes() == disk, cube
    for plane in ("shadow", "temperature"):
        assert small_render[plane].astype("<f4").tobytes() == (out / f"{plane}.img").read_bytes(), plane
    assert small_render["mask"].tobytes() == (out / "mask.img").read_bytes()
    assert small_render["curve_index"].astype("<u2").tobytes() == (out / "curve-index.img").read_bytes()
    assert small_render["object_id"].astype("<u2").tobytes() == (out / "object-id.img").read_bytes()


def test_radiance_and_truth_arrays(small_scene, small_render):
    out = small_render
    assert small_scene.products == [
        "reflectance", "shaded", "radiance", "abundance", "shadow", "temperature", "object_id",
        "curve_index", "mask", "material", "hits",
    ]
    assert sorted(out) == sorted(small_scene.products)
    classes = len(small_scene.materials) + 1
    assert out["radiance"].shape == out["reflectance"].shape and out["radiance"].dtype == np.float32
    assert out["abundance"].shape == (38, 45, classes)
    # Each pixel's shares of its rays sum to 1; the last class is the rays that hit nothing.
    np.testing.assert_allclose(out["abundance"].sum(axis=2), 1.0, atol=1e-6)
    miss = out["mask"] == 0
    assert (out["abundance"][miss][:, -1] == 1.0).all()
    hit = ~miss
    assert ((out["shadow"][hit] >= 0) & (out["shadow"][hit] <= 1)).all()
    assert (out["shadow"][miss] == small_scene.nodata).all()
    # Both labels come from the centre ray: it hit an object exactly where it hit a material.
    assert ((out["object_id"] > 0) == (out["material"] > 0)).all() and (out["object_id"][miss] == 0).all()
    assert (out["radiance"][hit] > 0).all()


def test_windows_equal_crops_of_the_full_render(small_scene, small_render):
    for col, row, w, h in [(0, 0, 45, 38), (7, 3, 13, 11), (44, 37, 1, 1), (0, 20, 45, 18)]:
        part = small_scene.render(window=(col, row, w, h), threads=1)
        for name, a in part.items():
            assert same_bits(a, small_render[name][row : row + h, col : col + w]), (name, col, row)


def test_products_selects_outputs(small_scene):
    out = small_scene.render(window=(0, 0, 4, 4), products=["mask", "reflectance"])
    assert sorted(out) == ["mask", "reflectance"]
    with pytest.raises(mottle.UsageError, match="no product 'albedo' for this scene: expected some of reflectance, shaded, radiance"):
        small_scene.render(products=["albedo"])


def test_replace_by_dotted_path_and_kwargs(small_scene, small_render):
    a = small_scene.replace({"render.seed": 7})
    b = small_scene.replace(render__seed=7)
    assert a.seed == b.seed == 7 and a.toml == b.toml
    assert "seed = 7" in a.toml and small_scene.seed == 2024
    ra = a.render(window=(0, 0, 45, 38))
    assert same_bits(ra["reflectance"], b.render()["reflectance"])
    assert not same_bits(ra["reflectance"], small_render["reflectance"])
    sun = small_scene.replace({"illumination.sun_zenith": 30, "object.3.translate": [0.0, 0.0, 1.0]})
    assert sun.sun[0] == 30.0


def test_pickle_and_dict_round_trips(small_scene, small_render, demo_path):
    back = pickle.loads(pickle.dumps(small_scene))
    assert back.toml == small_scene.toml
    assert same_bits(back.render()["reflectance"], small_render["reflectance"])
    d = small_scene.to_dict()
    assert d["camera"]["width"] == 45 and d["material"][0]["name"] == "terrain"
    again = mottle.Scene.from_dict(d, base_dir=demo_path.parent)
    assert same_bits(again.render()["reflectance"], small_render["reflectance"])
    text = mottle.Scene.from_toml(small_scene.toml, base_dir=demo_path.parent)
    assert same_bits(text.render()["shaded"], small_render["shaded"])


def test_to_xarray_has_bands_and_attributes(small_scene):
    ds = small_scene.to_xarray(window=(2, 3, 5, 4))
    assert ds.reflectance.dims == ("y", "x", "band")
    assert np.array_equal(ds.wavelength.values, small_scene.wavelengths)
    assert np.allclose(ds.fwhm.values, 0.012)
    assert list(ds.col.values) == [2, 3, 4, 5, 6] and list(ds.row.values) == [3, 4, 5, 6]
    assert ds.attrs["seed"] == 2024 and ds.attrs["materials"] == small_scene.materials
    assert ds.attrs["sun_zenith_deg"] == 40.0
    assert ds.abundance.dims == ("y", "x", "class")
    assert list(ds["class"].values) == small_scene.materials + ["none"]
    assert ds.radiance.attrs["units"] == "W m-2 sr-1 um-1" and ds.shadow.dims == ("y", "x")


ORTHO = """
[sensor]
wavelengths = [0.5, 0.6]
[camera]
kind = "orthographic"
centre = [0.0, 0.0]
gsd = 0.5
width = 4
height = 2
[[material]]
name = "flat"
curves = "curves.csv"
[[object]]
kind = "plane"
material = "flat"
size = 100.0
"""


def test_orthographic_grid_and_a_hand_worked_render(tmp_path):
    (tmp_path / "curves.csv").write_text("wavelength,a\n0.4,0.2\n0.7,0.5\n")
    scene = mottle.Scene.from_toml(ORTHO, base_dir=tmp_path)
    ds = scene.to_xarray()
    assert list(ds.x.values) == [-0.75, -0.25, 0.25, 0.75]
    assert sorted(ds.y.values) == [-0.25, 0.25]
    # A flat curve from 0.2 at 0.4 µm to 0.5 at 0.7 µm, seen on every pixel; the sensor's
    # Gaussian bands (no fwhm: the band centres) sample the straight line.
    refl = ds.reflectance.values
    assert refl.shape == (2, 4, 2)
    assert np.allclose(refl[..., 0], 0.3, atol=1e-6) and np.allclose(refl[..., 1], 0.4, atol=1e-6)


def test_bad_inputs_raise_mottle_errors_with_mottles_messages(small_scene, tmp_path, demo_path):
    with pytest.raises(mottle.UsageError) as e:
        small_scene.render(window=(40, 0, 6, 2))
    assert str(e.value) == (
        "window 40,0,6,2 (col,row,width,height) reaches column 46 and row 2, outside the 45×38 "
        "image: expected col + width ≤ 45 and row + height ≤ 38"
    )
    with pytest.raises(mottle.UsageError, match="'render.seed' is an integer in the scene file, got a string"):
        small_scene.replace({"render.seed": "seven"})
    with pytest.raises(mottle.UsageError, match="the scene has no 'sensr'"):
        small_scene.replace({"sensr.start": 0.5})
    d = small_scene.to_dict()
    d["render"]["colour"] = "red"
    with pytest.raises(mottle.ParseError, match="unknown field `colour`"):
        mottle.Scene.from_dict(d, base_dir=demo_path.parent)
    d = small_scene.to_dict()
    d["sensor"] = {"wavelengths": [0.6, 0.5]}
    with pytest.raises(mottle.MottleError, match="increas"):
        mottle.Scene.from_dict(d, base_dir=demo_path.parent)
    d["sensor"] = {"wavelengths": [0.5, float("nan")]}
    with pytest.raises(mottle.MottleError):
        mottle.Scene.from_dict(d, base_dir=demo_path.parent)
    with pytest.raises(mottle.UsageError, match="a object has no TOML form"):
        small_scene.replace({"render.seed": object()})
    with pytest.raises(mottle.FileError, match="no-such.toml"):
        mottle.Scene.load(tmp_path / "no-such.toml")
    with pytest.raises(mottle.ParseError, match=r"<scene text>:2:"):
        mottle.Scene.from_toml("[sensor]\nstart = \n", base_dir=tmp_path)
    assert issubclass(mottle.ParseError, mottle.MottleError)


def test_render_releases_the_gil(demo_path):
    scene = mottle.Scene.load(demo_path).replace({"camera.width": 256, "camera.height": 192})
    ticks = 0
    done = threading.Event()

    def render():
        scene.render(threads=1)
        done.set()

    t = threading.Thread(target=render)
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    seconds = time.perf_counter() - start
    # The main thread kept running Python while the render ran: held, the GIL would allow one
    # or two ticks at most.
    assert ticks >= 20, (ticks, seconds)


def test_keyboard_interrupt_arrives_within_a_second(demo_path):
    script = textwrap.dedent(
        f"""
        import os, signal, threading, time, mottle
        # Python leaves SIGINT ignored when it starts with it ignored (a batch job started in
        # the background): install its KeyboardInterrupt handler, as an interactive run has it.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        scene = mottle.Scene.load({str(demo_path)!r}).replace({{"render.rays_per_pixel": 64}})
        def interrupt():
            time.sleep(1.0)
            global sent
            sent = time.perf_counter()
            os.kill(os.getpid(), signal.SIGINT)
        threading.Thread(target=interrupt, daemon=True).start()
        try:
            scene.render(threads=1)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - sent)
        """
    )
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    word, *rest = p.stdout.split()
    assert word == "interrupted", p.stdout
    assert float(rest[0]) < 1.0, p.stdout
