"""At-sensor radiance against an independent numpy evaluation of the radiance equation.

    python check_radiance.py MOTTLE_BINARY

A flat plane of one material (a real marsh-canopy spectrum, or a made-up LWIR reflectance) under
a nadir orthographic camera and a sun at 35° from the zenith, rendered with `[radiometry]`
(the bundled E-490 or G173 Sun, an atmosphere table written here on a grid of its own, a
temperature). numpy forms L = τ_v·[ρ/π·(E_sun·τ_s·cos θ + E_sky) + ρ·L_down + (1 − ρ)·B(λ, T)]
+ L_path on the union of the three grids, then integrates it through each band's Gaussian
(±1.5 FWHM, trapezoids on 20 001 points) or takes it at the band centre without FWHM. Every
band of every pixel must agree to 1e-5 relative. Exits non-zero on a mismatch.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
H, C, K = 6.62607015e-34, 299792458.0, 1.380649e-23
ZENITH = 35.0


def planck(um, t):
    lam = um * 1e-6
    return 2 * H * C**2 / lam**5 / np.expm1(H * C / (lam * K * t)) * 1e-6


def solar(name):
    if name == "e490":
        a = np.loadtxt(ROOT / "data/solar/e490_00a.dat", comments="#")
        return a[:, 0], a[:, 1]
    a = np.loadtxt(ROOT / "data/solar/ASTMG173.csv", delimiter=",", skiprows=2)
    return a[:, 0] * 1e-3, a[:, 1] * 1e3


def atmosphere(lo, hi, step, thermal):
    """A smooth made-up table on a grid offset from everyone else's."""
    w = np.arange(lo, hi, step) + 0.00137
    tau_s = 0.55 + 0.35 * np.exp(-((w - 1.0) ** 2)) - 0.2 * np.exp(-(((w - 1.4) / 0.03) ** 2))
    tau_v = 0.6 + 0.3 * np.cos(3 * w) ** 2
    path = 20.0 * np.exp(-w) + 0.5 * thermal
    sky = 80.0 * np.exp(-1.5 * w) + 1.0
    cols = [w, tau_s, tau_v, path, sky]
    if thermal:
        cols.append(2.0 + 0.3 * np.sin(w))
    return np.column_stack(cols)


def read_envi(hdr):
    fields = {}
    for line in hdr.read_text().splitlines():
        if "=" in line:
            k, v = line.split("=", 1)
            fields[k.strip()] = v.strip()
    n = [int(fields[k]) for k in ("lines", "bands", "samples")]
    assert fields["interleave"] == "bil" and fields["data type"] == "4", fields
    assert fields["data units"] == "W m-2 sr-1 um-1", fields.get("data units")
    return np.fromfile(hdr.with_suffix(".bil"), dtype="<f4").reshape(n)


def expected(curve, sun, atm, temperature, distance, centres, fwhm):
    wl, rho = curve
    ws, es = sun
    es = es / distance**2
    if fwhm is None:
        lo, hi = centres[0], centres[-1]
    else:
        lo, hi = np.min(centres - 1.5 * fwhm), np.max(centres + 1.5 * fwhm)
    u = np.union1d(np.union1d(wl, ws), atm[:, 0])
    u = np.union1d(u[(u > lo) & (u < hi)], [lo, hi])
    at = lambda x, col: np.interp(x, atm[:, 0], atm[:, col])

    def radiance(x):
        r = np.interp(x, wl, rho)
        down = at(x, 5) if atm.shape[1] > 5 else 0.0
        return at(x, 2) * (
            r / np.pi * (np.interp(x, ws, es) * at(x, 1) * np.cos(np.radians(ZENITH)) + at(x, 4))
            + r * down
            + (1 - r) * planck(x, temperature)
        ) + at(x, 3)

    if fwhm is None:
        return radiance(centres)
    f = radiance(u)
    sigma = fwhm / (2 * np.sqrt(2 * np.log(2)))
    out = []
    for c in centres:
        x = np.linspace(c - 1.5 * fwhm, c + 1.5 * fwhm, 20001)
        g = np.exp(-0.5 * ((x - c) / sigma) ** 2)
        out.append(np.trapezoid(g * np.interp(x, u, f), x) / np.trapezoid(g, x))
    return np.array(out)


def case(mottle, d, name, curve, sun, atm, temperature, distance, centres, fwhm):
    d = d / name
    d.mkdir()
    np.savetxt(d / "curve.csv", np.column_stack(curve), delimiter=",", header="wavelength_um,rho",
               comments="", fmt="%.9g")
    np.savetxt(d / "atm.csv", atm, delimiter=",", fmt="%.9g",
               header="wavelength_um,tau_sun,tau_view,path_radiance,sky_irradiance,downwelling",
               comments="")
    band_keys = f"wavelengths = [{', '.join(repr(float(c)) for c in centres)}]\n"
    if fwhm is not None:
        band_keys += f"fwhm = {fwhm}\n"
    scene = f"""[sensor]
{band_keys}
[camera]
kind = "orthographic"
centre = [4.0, 3.0]
gsd = 1.0
width = 8
height = 6

[render]
rays_per_pixel = 1

[illumination]
sun_zenith = {ZENITH}
sun_azimuth = 120.0

[radiometry]
solar = "{sun}"
earth_sun_distance = {distance}
atmosphere = "atm.csv"

[[material]]
name = "m"
curves = "curve.csv"
temperature = {temperature}

[[object]]
kind = "plane"
material = "m"
size = [20.0, 20.0]
"""
    (d / "scene.toml").write_text(scene)
    subprocess.run([mottle, "render", str(d / "scene.toml"), "-o", str(d / "out"), "--quiet"],
                   check=True)
    got = read_envi(d / "out/radiance.hdr").astype(np.float64)
    want = expected(curve, solar(sun), atm, temperature, distance, centres, fwhm)
    rel = np.abs(got - want[None, :, None]) / np.abs(want)[None, :, None]
    print(f"{name}: {len(centres)} bands, max relative error {rel.max():.2e} "
          f"(radiance {want.min():.4g}–{want.max():.4g} W m-2 sr-1 um-1)")
    if not rel.max() < 1e-5:
        b = int(np.argmax(rel.max(axis=(0, 2))))
        sys.exit(f"{name}: band {b} ({centres[b]} um): mottle {got[0, b, 0]} vs numpy {want[b]}")


def main():
    mottle = sys.argv[1]
    marsh = np.genfromtxt(ROOT / "data/spectra/usgs_splib07/vegetation_marsh_canopy.csv",
                          delimiter=",", skip_header=1, usecols=(0, 1))
    lwir_w = np.arange(7.0, 13.0001, 0.05)
    lwir = (lwir_w, 0.03 + 0.02 * np.sin(2.0 * lwir_w) + 0.01 * (lwir_w > 9.5))
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        vnir = np.round(np.arange(0.42, 2.4001, 0.01), 6)
        case(mottle, d, "vnir-swir-fwhm", (marsh[:, 0], marsh[:, 1]), "e490",
             atmosphere(0.35, 2.6, 0.0071, False), 310.0, 0.9861, vnir, 0.012)
        case(mottle, d, "vnir-swir-centres-g173", (marsh[:, 0], marsh[:, 1]), "g173",
             atmosphere(0.35, 2.6, 0.0071, False), 310.0, 1.0167, vnir[::7] + 0.0033, None)
        case(mottle, d, "lwir-fwhm", lwir, "e490", atmosphere(7.5, 12.6, 0.037, True), 300.15,
             1.0, np.round(np.arange(8.0, 12.0001, 0.1), 6), 0.1)
    print("radiance: mottle matches numpy in every band")


if __name__ == "__main__":
    main()
