#!/usr/bin/env python3
"""Browser and API check of `mottle view` on a rendered folder (the demo's output in CI).

Starts `MOTTLE view DIR --no-open --port 0`, reads the address from its first stdout line, then
- API: `/api/pixel` equals the cubes read by Spectral Python for 100 random pixels (reflectance
  and shaded spectra, curve index, mask, and the material of material.png read by GDAL);
  traversal attempts (`..`, `%2e%2e`, absolute paths, encoded slashes) get 404; malformed query
  values get 400; a POST gets 405;
- browser (headless Chromium driven by selenium): the page loads, a click on a pixel plots that
  pixel's spectrum (the values the plot drew from, read back from its data attribute, equal
  Spectral Python's), the band slider and the `]` key change the band shown, and a screenshot
  of the page is saved and is not blank;
- Ctrl-C (SIGINT) ends the viewer with exit code 0.

usage: check_view.py MOTTLE DIR [SCREENSHOT]   (exit 0 when every check passes; one line a check)
"""
import http.client
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import rasterio
import rasterio.errors
import spectral

failures = []
warnings.filterwarnings("ignore", category=rasterio.errors.NotGeoreferencedWarning)


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def get(port, path, method="GET"):
    """A raw request: http.client sends the path exactly as given (no normalisation)."""
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    c.request(method, path, headers={"Host": f"127.0.0.1:{port}"})
    r = c.getresponse()
    body = r.read()
    c.close()
    return r.status, body


def api_checks(port, folder):
    refl = spectral.open_image(str(folder / "reflectance.hdr")).open_memmap()
    shaded = spectral.open_image(str(folder / "shaded.hdr")).open_memmap()
    index = spectral.open_image(str(folder / "curve-index.hdr")).open_memmap()
    mask = spectral.open_image(str(folder / "mask.hdr")).open_memmap()
    with rasterio.open(folder / "material.png") as src:
        material = src.read(1)
    names = {m["value"]: m["name"] for m in json.loads((folder / "materials.json").read_text())["materials"]}
    lines, samples, bands = refl.shape

    status, body = get(port, "/api/info")
    info = json.loads(body)
    check(status == 200 and (info["width"], info["height"], info["bands"]) == (samples, lines, bands),
          f"/api/info: {info['width']}×{info['height']}×{info['bands']} = SPy's {samples}×{lines}×{bands}")
    hdr_wl = np.asarray(spectral.open_image(str(folder / "reflectance.hdr")).bands.centers, dtype=float)
    check(np.array_equal(np.asarray(info["wavelength"]), hdr_wl),
          "/api/info wavelengths (µm) equal the header's")

    rng = np.random.default_rng(18)
    bad = []
    for col, row in zip(rng.integers(0, samples, 100), rng.integers(0, lines, 100)):
        status, body = get(port, f"/api/pixel?col={col}&row={row}")
        p = json.loads(body)
        ok = (status == 200
              and np.array_equal(np.asarray(p["reflectance"], dtype=np.float64), refl[row, col, :].astype(np.float64))
              and np.array_equal(np.asarray(p["shaded"], dtype=np.float64), shaded[row, col, :].astype(np.float64))
              and p["curve-index"] == int(index[row, col, 0])
              and p["mask"] == int(mask[row, col, 0])
              and p["material"]["value"] == int(material[row, col])
              and p["material"]["name"] == names.get(int(material[row, col])))
        if not ok:
            bad.append((int(col), int(row)))
    check(not bad, f"/api/pixel equals Spectral Python (and GDAL for material.png) at 100 random pixels"
          + (f"; differs at {bad[:5]}" if bad else ""))

    status, body = get(port, "/api/band/10.png?stretch=minmax")
    check(status == 200 and body[:8] == b"\x89PNG\r\n\x1a\n", "/api/band/10.png is a PNG")

    outside = folder.resolve().parent
    secret = outside / "view-check-secret.txt"
    secret.write_text("outside the folder\n")
    try:
        for path in ["/files/../view-check-secret.txt", "/files/%2e%2e/view-check-secret.txt",
                     "/files/%2E%2E%2Fview-check-secret.txt", "/files/..%2fview-check-secret.txt",
                     f"/files/{secret}", f"/files/%2F{str(secret).lstrip('/')}",
                     "/files/scene/../report.json", "/files/./report.json", "/files/..\\view-check-secret.txt",
                     "/../view-check-secret.txt", "/files/%252e%252e/view-check-secret.txt",
                     "/files/", "/files/scene", "/files/no-such-file"]:
            status, body = get(port, path)
            check(status == 404 and b"outside the folder" not in body, f"GET {path} → 404 (got {status})")
    finally:
        secret.unlink()
    status, _ = get(port, "/files/report.json")
    check(status == 200, "GET /files/report.json (inside) → 200")
    for path in ["/api/pixel?col=-1&row=0", f"/api/pixel?col={samples}&row=0", "/api/pixel?col=1",
                 "/api/pixel?col=1.5&row=2", "/api/pixel?col=%zz&row=1", f"/api/band/{bands}.png",
                 "/api/band/x.png", "/api/band/1.png?stretch=percent:60", "/api/band/1.png?stretch=range:2:1",
                 "/api/band/1.png?product=nope"]:
        status, body = get(port, path)
        msg = json.loads(body).get("error", "") if body.startswith(b"{") else ""
        check(status == 400 and msg, f"GET {path} → 400 '{msg}'")
    status, _ = get(port, "/api/info", method="POST")
    check(status == 405, f"POST /api/info → 405 (got {status})")
    return refl


def browser_checks(url, refl, shot):
    from selenium import webdriver
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    opts = webdriver.ChromeOptions()
    profile = tempfile.mkdtemp(prefix="mottle-view-chromium.")
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", f"--user-data-dir={profile}", "--window-size=1400,900"]:
        opts.add_argument(flag)
    chromium = next((p for p in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] if os.path.exists(p)), None)
    if chromium:
        opts.binary_location = chromium
    driver_path = next((p for p in ["/usr/bin/chromedriver"] if os.path.exists(p)), None)
    service = webdriver.ChromeService(executable_path=driver_path) if driver_path else None
    driver = webdriver.Chrome(options=opts, service=service)
    try:
        driver.get(url)
        wait = WebDriverWait(driver, 30)
        wait.until(lambda d: d.execute_script("return document.body.dataset.ready") == "1")
        check(True, "page loaded (info, preview, centre pixel)")

        image = driver.find_element(By.ID, "image")
        lines, samples, _ = refl.shape
        col, row = samples * 3 // 10, lines * 6 // 10
        w, h = image.size["width"], image.size["height"]
        # selenium 4 offsets are from the element's centre; aim at the pixel's centre.
        dx = (col + 0.5) * w / samples - w / 2
        dy = (row + 0.5) * h / lines - h / 2
        ActionChains(driver).move_to_element_with_offset(image, dx, dy).click().perform()
        plot = driver.find_element(By.ID, "plot")
        wait.until(lambda d: plot.get_attribute("data-col") not in (None, str(samples >> 1)))
        # selenium rounds offsets to whole CSS pixels: the pixel hit may be a neighbour.
        col_hit, row_hit = int(plot.get_attribute("data-col")), int(plot.get_attribute("data-row"))
        check(abs(col_hit - col) <= 1 and abs(row_hit - row) <= 1,
              f"click aimed at pixel ({col}, {row}) selected ({col_hit}, {row_hit})")
        col, row = col_hit, row_hit
        plotted = json.loads(plot.get_attribute("data-values"))
        check(np.array_equal(np.asarray(plotted, dtype=np.float64), refl[row, col, :].astype(np.float64)),
              f"click on pixel ({col}, {row}): the plotted reflectance equals Spectral Python's")
        path = driver.find_element(By.CSS_SELECTOR, f'#plot path[data-product="reflectance"][data-pixel="{col},{row}"]')
        drawn = json.loads(path.get_attribute("data-values"))
        n_points = path.get_attribute("d").count("L") + path.get_attribute("d").count("M")
        valid = int(np.sum(refl[row, col, :] != -9999))
        check(drawn == plotted and n_points == valid,
              f"the reflectance line is drawn through {n_points} points (valid bands: {valid})")

        slider = driver.find_element(By.ID, "band")
        before = int(slider.get_attribute("value"))
        slider.click()
        for _ in range(5):
            slider.send_keys(Keys.ARROW_RIGHT)
        target = int(slider.get_attribute("value"))
        wait.until(lambda d: image.get_attribute("data-shown") == f"reflectance:{target}")
        check(target != before, f"band slider moved from band {before} to {target}; the image shows it")
        driver.find_element(By.TAG_NAME, "body").send_keys("]")
        wait.until(lambda d: image.get_attribute("data-shown") == f"reflectance:{target + 1}")
        check(True, "the ] key steps to the next band")

        driver.find_element(By.TAG_NAME, "body").send_keys("p")
        pins = driver.find_elements(By.CSS_SELECTOR, "#pins .pin")
        check(len(pins) == 1, "P pins the selected pixel")

        driver.save_screenshot(str(shot))
        with rasterio.open(shot) as src:
            px = src.read()
        colours = len(np.unique(px[:3].reshape(3, -1).T, axis=0))
        check(px.shape[0] >= 3 and px[:3].std() > 10 and colours > 100,
              f"screenshot {shot}: {px.shape[2]}×{px.shape[1]}, {colours} colours, std {px[:3].std():.1f}")
        # The image area itself shows the band (not black).
        r = driver.execute_script("const r = document.getElementById('image').getBoundingClientRect();"
                                  "return [r.left, r.top, r.width, r.height, window.devicePixelRatio];")
        s = r[4]
        crop = px[:3, int(r[1] * s):int((r[1] + r[3]) * s), int(r[0] * s):int((r[0] + r[2]) * s)]
        check(crop.size > 0 and crop.std() > 10, f"the band image on screen is not blank (std {crop.std():.1f})")
    finally:
        driver.quit()


def main():
    mottle, folder = sys.argv[1], Path(sys.argv[2])
    shot = Path(sys.argv[3]) if len(sys.argv) > 3 else folder.parent / "view-screenshot.png"
    proc = subprocess.Popen([mottle, "view", str(folder), "--no-open", "--port", "0"],
                            stdout=subprocess.PIPE, text=True)
    try:
        url = proc.stdout.readline().strip()
        check(url.startswith("http://127.0.0.1:") and url.endswith("/"), f"first stdout line is the address: {url}")
        port = int(url.rsplit(":", 1)[1].rstrip("/"))
        refl = api_checks(port, folder)
        browser_checks(url, refl, shot)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            code = proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            code = None
    check(code == 0, f"SIGINT ends the viewer with exit code 0 (got {code})")
    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        sys.exit(1)
    print("all view checks passed")


if __name__ == "__main__":
    main()
