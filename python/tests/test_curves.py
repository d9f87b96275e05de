"""mottle.Curves, read_curves, expand, stats, select and select_cube: equal to the CLI's files."""

import json
import pickle
import subprocess
import warnings

import numpy as np
import pytest

import mottle
from conftest import REPO

SAND = REPO / "data" / "spectra" / "earthlib" / "bare_sand.csv"
MARSH = REPO / "data" / "spectra" / "usgs_splib07" / "vegetation_marsh_canopy.csv"
GRAVEL = REPO / "data" / "textures" / "gravel.png"


def cli(mottle_bin, *args, cwd=None) -> str:
    p = subprocess.run([str(mottle_bin), *map(str, args), "--quiet"], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, p.stderr
    return p.stdout


def base_of(a: np.ndarray):
    while isinstance(a.base, np.ndarray):
        a = a.base
    return a.base


def write_pgm(path, img: np.ndarray) -> None:
    """A binary 8- or 16-bit PGM (P5; 16-bit samples are big-endian)."""
    h, w = img.shape
    maxval = 255 if img.dtype == np.uint8 else 65535
    data = img.astype(">u2").tobytes() if maxval == 65535 else img.tobytes()
    path.write_bytes(f"P5\n{w} {h}\n{maxval}\n".encode() + data)


def test_read_curves_views_the_rust_buffer():
    c = mottle.read_curves(SAND)
    assert c.values.shape == (c.n_curves, c.n_bands) == (len(c.names), len(c.wavelengths))
    assert c.values.dtype == np.float64 and c.names[0] == "lbxsxx.011-"
    assert np.all(np.diff(c.wavelengths) > 0) and 0.3 < c.wavelengths[0] < c.wavelengths[-1] < 2.6
    # No copy: the arrays view memory the Curves object owns, and cannot be written.
    for a in (c.values, c.wavelengths):
        assert base_of(a) is c and not a.flags.owndata and not a.flags.writeable
    with pytest.raises(ValueError):
        c.values[0, 0] = 1.0
    # The view keeps its owner alive.
    v = mottle.read_curves(SAND).values
    assert v.sum() > 0
    assert c.sources == [str(SAND)] and len(c) == c.n_curves


def test_curves_from_arrays_and_round_trips_in_every_format(tmp_path):
    wl = np.array([0.4, 0.5, 0.6, 0.7])
    values = np.array([[0.1, 0.2, 0.3, 0.4], [0.05, 0.15, 0.25, 0.125]])
    c = mottle.Curves(wl, values, names=["a", "b"])
    assert c.names == ["a", "b"] and np.array_equal(c.values, values)
    assert mottle.Curves(wl, values[0]).names == ["curve_1"]
    for ext in ("csv", "sli", "ems"):
        path = tmp_path / f"c.{ext}"
        c.write(path, description="hand-made")
        back = mottle.read_curves(path)
        assert np.array_equal(back.wavelengths, wl), ext
        if ext == "sli":  # float32 on disk
            assert np.array_equal(back.values, values.astype(np.float32)), ext
        else:  # text: shortest round-trip digits (.ems: of the emissivity 1 − ρ)
            assert np.allclose(back.values, values, atol=1e-12, rtol=0), ext
    assert (tmp_path / "c.ems.provenance.txt").read_text() == "hand-made\n"
    assert (tmp_path / "c.sli").exists() and (tmp_path / "c.hdr").exists()
    again = pickle.loads(pickle.dumps(c))
    assert np.array_equal(again.values, c.values) and again.names == c.names
    with pytest.raises(mottle.UsageError, match="writing USGS ASCII is not supported"):
        c.write(tmp_path / "c.txt")
    with pytest.raises(mottle.UsageError, match="unknown curve-file extension"):
        c.write(tmp_path / "c.xlsx")


@pytest.mark.parametrize("ext", ["csv", "sli", "ems"])
@pytest.mark.parametrize("clip", ["zero", "unit", "none"])
def test_expand_writes_the_bytes_of_mottle_expand(tmp_path, mottle_bin, ext, clip):
    cli(mottle_bin, "expand", SAND, "-o", tmp_path / f"cli.{ext}", "--count", 37, "--seed", 11, "--clip", clip)
    # The provenance line names the inputs as they were given: the same path here.
    fam = mottle.expand(mottle.read_curves(str(SAND)), 37, seed=11, clip=clip)
    assert fam.n_curves == 37 and fam.names[0] == "synthetic_00001"
    assert fam.description.startswith(f"mottle expand {mottle.__version__}: 37 synthetic curves")
    assert np.array_equal(mottle.expand(SAND, 37, seed=11, clip=clip).values, fam.values)
    fam.write(tmp_path / f"py.{ext}")
    names = [f"{{}}.{ext}"] + {"sli": ["{}.hdr"], "ems": [f"{{}}.{ext}.provenance.txt"]}.get(ext, [])
    for name in names:
        want = (tmp_path / name.format("cli")).read_bytes()
        got = (tmp_path / name.format("py")).read_bytes()
        assert got == want, name


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_expand_models_decimals_and_several_files(tmp_path, mottle_bin):
    cli(mottle_bin, "expand", SAND, MARSH, "-o", tmp_path / "cli.csv", "--count", 20, "--model", "lognormal", "--full-precision")
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        fam = mottle.expand([SAND, MARSH], 20, model="lognormal", decimals=None)
    fam.write(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    assert (fam.values > 0).all()
    # `clip="lognormal"` is the log-normal model (the spelling the API first had).
    alias = mottle.expand([SAND, MARSH], 20, clip="lognormal", decimals=None)
    assert np.array_equal(alias.values, fam.values)
    seven = mottle.expand(SAND, 5)
    assert np.array_equal(seven.values, np.round(seven.values, 7))
    with pytest.raises(mottle.UsageError, match="is not a clipping rule"):
        mottle.expand(SAND, 5, clip="half")
    with pytest.raises(mottle.UsageError, match="count 0"):
        mottle.expand(SAND, 0)


def test_stats_is_the_report_of_mottle_stats(tmp_path, mottle_bin):
    fam = mottle.expand(SAND, 200, seed=3)
    fam.write(tmp_path / "fam.csv")
    want = json.loads(cli(mottle_bin, "stats", tmp_path / "fam.csv", "--against", SAND, "--json"))
    for family in (fam, tmp_path / "fam.csv", str(tmp_path / "fam.csv")):
        got = mottle.stats(family, against=SAND)
        assert got == want
    assert mottle.stats(fam, against=[mottle.read_curves(SAND)]) == want
    alone = json.loads(cli(mottle_bin, "stats", tmp_path / "fam.csv", "--json"))
    assert mottle.stats(fam) == alone and alone["against"] is None
    assert want["curves"] == 200 and want["against"]["curves"] == mottle.read_curves(SAND).n_curves
    assert 0 < want["against"]["covariance_relative_frobenius"] < 1


def test_select_equals_mottle_select(tmp_path, mottle_bin):
    fam = mottle.expand(SAND, 300, seed=5)
    fam.write(tmp_path / "fam.csv")
    cli(mottle_bin, "select", "--family", tmp_path / "fam.csv", "--texture", GRAVEL, "--bandpass", "0.6:0.7",
        "-o", tmp_path / "cube.bil", "--index-map", tmp_path / "idx.img")
    idx = mottle.select(tmp_path / "fam.csv", textures=[(GRAVEL, (0.6, 0.7))])
    assert idx.dtype == np.uint16 and idx.ndim == 2
    assert idx.tobytes() == (tmp_path / "idx.img").read_bytes()
    # The family given as Curves chooses the same; the bandpass may be given in nm.
    assert np.array_equal(mottle.select(fam, [(GRAVEL, ("600nm", "700nm"))]), idx)
    cube = mottle.select_cube(fam, [(GRAVEL, (0.6, 0.7))])
    h, w = idx.shape
    assert cube.shape == (h, w, fam.n_bands) and cube.dtype == np.float32
    assert np.ascontiguousarray(cube.transpose(0, 2, 1)).tobytes() == (tmp_path / "cube.bil").read_bytes()
    assert base_of(cube) is not None and not cube.flags.owndata  # the Rust Vec, no copy


def test_select_with_array_textures_and_two_bands(tmp_path, mottle_bin):
    fam = mottle.expand(MARSH, 120, seed=9)
    fam.write(tmp_path / "fam.sli")
    rng = np.random.default_rng(4)
    vis = rng.integers(0, 256, (23, 31)).astype(np.uint8)
    nir = (rng.random((23, 31)) * 4000).astype(np.uint16)
    write_pgm(tmp_path / "vis.pgm", vis)
    write_pgm(tmp_path / "nir.pgm", nir)
    cli(mottle_bin, "select", "--family", tmp_path / "fam.sli", "--texture", tmp_path / "vis.pgm", "--bandpass", "0.6:0.7",
        "--texture", tmp_path / "nir.pgm", "--bandpass", "0.8:0.9", "-o", tmp_path / "cube.bsq", "--index-map", tmp_path / "idx.hdr")
    idx = mottle.select(fam, [(vis, (0.6, 0.7)), (nir, (0.8, 0.9))])
    assert idx.tobytes() == (tmp_path / "idx.img").read_bytes()
    from_files = mottle.select(fam, [(tmp_path / "vis.pgm", (0.6, 0.7)), (tmp_path / "nir.pgm", (0.8, 0.9))])
    assert np.array_equal(idx, from_files)
    cube = mottle.select_cube(fam, [(vis, (0.6, 0.7)), (nir, (0.8, 0.9))])
    # BSQ on disk: band after band.
    assert np.ascontiguousarray(cube.transpose(2, 0, 1)).tobytes() == (tmp_path / "cube.bsq").read_bytes()
    # float textures: the same choice as the float32 array (float64 is read as float32).
    f = rng.random((5, 6))
    assert np.array_equal(mottle.select(fam, [(f, (0.6, 0.7))]), mottle.select(fam, [(f.astype(np.float32), (0.6, 0.7))]))


def test_random_select_equals_mottle_select_random(tmp_path, mottle_bin):
    fam = mottle.expand(SAND, 50, seed=2)
    fam.write(tmp_path / "fam.csv")
    cli(mottle_bin, "select", "--family", tmp_path / "fam.csv", "--random", "--size", "17x9", "--seed", 4,
        "--material", "sand", "-o", tmp_path / "cube.bip", "--index-map", tmp_path / "idx.img")
    idx = mottle.select(fam, size=(17, 9), seed=4, material="sand")
    assert idx.shape == (9, 17) and idx.tobytes() == (tmp_path / "idx.img").read_bytes()
    cube = mottle.select_cube(fam, size=(17, 9), seed=4, material="sand")
    assert cube.tobytes() == (tmp_path / "cube.bip").read_bytes()  # BIP is the array's order
    assert not np.array_equal(idx, mottle.select(fam, size=(17, 9), seed=4, material=1))


def test_a_large_family_indexes_with_uint32():
    wl = np.array([0.5, 0.6])
    values = np.linspace(0.01, 0.99, 70_000 * 2).reshape(70_000, 2)
    fam = mottle.Curves(wl, values)
    idx = mottle.select(fam, size=(8, 8), seed=1)
    assert idx.dtype == np.uint32 and idx.max() < 70_000


def test_bad_inputs_raise_mottle_errors(tmp_path):
    fam = mottle.read_curves(SAND)
    cases = [
        (lambda: mottle.select(fam, [(np.zeros((4, 4, 3), np.uint8), (0.6, 0.7))]), mottle.UsageError,
         r"textures\[0\]: a 3-D array of shape \[4, 4, 3\]: expected a 2-D texture"),
        (lambda: mottle.select(fam, [(np.zeros((4, 4), np.int64), (0.6, 0.7))]), mottle.UsageError,
         "dtype int64: expected uint8, uint16 or float32"),
        (lambda: mottle.select(fam, [(np.array([[0.1, np.nan]]), (0.6, 0.7))]), mottle.ParseError,
         r"pixel \(col 1, row 0\) of band 1 is NaN: expected a finite value"),
        (lambda: mottle.select(fam, [(GRAVEL, (0.7, 0.6))]), mottle.UsageError, "must be below the upper edge"),
        (lambda: mottle.select(fam, [(GRAVEL, (float("nan"), 0.6))]), mottle.UsageError, "two finite positive wavelengths"),
        (lambda: mottle.select(fam, [(GRAVEL, (0.6, 0.7)), (np.zeros((3, 3), np.uint8), (0.8, 0.9))]),
         mottle.InvalidValueError, "texture bands must be the same size"),
        (lambda: mottle.select(fam, [GRAVEL]), mottle.UsageError, r"expected \(image, \(lo, hi\)\)"),
        (lambda: mottle.select(fam), mottle.UsageError, "nothing drives the choice"),
        (lambda: mottle.select(fam, [(tmp_path / "none.png", (0.6, 0.7))]), mottle.MottleError, "none.png"),
        (lambda: mottle.select("no.csv", size=(2, 2)), mottle.FileError, "no.csv"),
        (lambda: mottle.select(fam, size=(0, 2)), mottle.UsageError, "two positive pixel counts"),
        (lambda: mottle.Curves([0.5, 0.4], [[0.1, 0.2]]), mottle.InvalidValueError,
         r"wavelengths: wavelength #2 \(0.4\) is not greater than wavelength #1"),
        (lambda: mottle.Curves([0.4, 0.5], [[0.1, np.nan]]), mottle.InvalidValueError,
         "has a non-finite value"),
        (lambda: mottle.Curves([0.4, 0.5], [["a", "b"]]), mottle.UsageError, "dtype <U1: expected real numbers"),
        (lambda: mottle.Curves([0.4, 0.5], [[0.1, 0.2, 0.3]]), mottle.UsageError, "there are 2 wavelengths"),
        (lambda: mottle.Curves([0.4, 0.5], np.zeros((1, 1, 2))), mottle.UsageError, "a 3-D array"),
        (lambda: mottle.Curves([[0.4, 0.5]], [[0.1, 0.2]]), mottle.UsageError, "expected one dimension"),
        (lambda: mottle.Curves([0.4, 0.5], [[10.0, 50.0]]), mottle.MottleError, "percent"),
        (lambda: mottle.Curves([0.4, 0.5], [[0.1, 0.2]], names=["a", "b"]), mottle.UsageError, "2 names for 1 curves"),
        (lambda: mottle.expand(object(), 3), mottle.UsageError, "a object is not curves"),
        (lambda: mottle.stats(fam, against=[fam, 3]), mottle.UsageError, r"against\[1\]: a int is not curves"),
        (lambda: mottle.read_curves(tmp_path / "x.csv"), mottle.FileError, "x.csv"),
    ]
    for call, kind, message in cases:
        with pytest.raises(kind, match=message):
            call()
    # Scaled percent values are accepted.
    assert mottle.Curves([0.4, 0.5], [[10.0, 50.0]], scale=0.01).values[0, 1] == 0.5
