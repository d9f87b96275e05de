#!/usr/bin/env python3
"""Seed corpora for mottle's fuzz targets, made from the real files in the repository.

    python3 fuzz/make_seeds.py            # writes fuzz/corpus/<target>/seed_*

Standard library only (zlib, struct), so it runs anywhere the fuzzer does. Real files are cut
down to a few kilobytes while keeping their structure (the fuzzer's inputs stay small and fast):

- curves_csv:   the first rows of every CSV under data/spectra (real headers, real numbers);
- curves_ems:   every .ems under data/dirsig, each curve cut to its first rows (count kept right),
                both the CURVE_BEGIN and the old wavenumber layout;
- curves_usgs:  the USGS splib07 record and wavelength file of tests/fixtures, cut to the first
                channels (deleted channels included), record NUL wavelengths;
- envi_header, envi_image, envi_sli: ENVI pairs (header NUL data) in every interleave and data
                type, pixel values cropped from data/textures, and a spectral library of the real
                earthlib asphalt spectra;
- raster_png, raster_pgm, raster_tiff: 16×16 crops of the real textures in the variants mottle
                reads (8/16-bit, gray/RGB/alpha/palette, P2/P5, strips/tiles, planar, deflate,
                big endian);
- scene_toml:   the demo scene, the docs/scene-format.md example and the scenes of
                tests/it/scene/scene_file.rs, their paths pointed at fuzz/scene_assets/ (make_scene_assets.py)
                and their images made small (16×16 pixels), plus a few written for the other keys;
- obj_mesh:     the demo pole, the cut UV sphere of scene_assets and hand-written meshes (negative
                indices, i/t, i/t/n and i//n references, quads and n-gons, usemtl, g and o,
                degenerate and shared-edge faces, far-off coordinates).
"""

import os
import re
import struct
import sys
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(OUT, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- curve files


def csv_seeds():
    base = os.path.join(ROOT, "data", "spectra")
    for sub in sorted(os.listdir(base)):
        for name in sorted(os.listdir(os.path.join(base, sub))):
            if not name.endswith(".csv") or name.endswith(".samples.csv"):
                continue
            with open(os.path.join(base, sub, name)) as f:
                lines = f.read().splitlines()
            # Header plus the first rows; at most 6 curves so a row stays short.
            rows = [",".join(l.split(",")[:7]) for l in lines[:25]]
            put("curves_csv", f"{sub}_{name}", "\n".join(rows) + "\n")
    put("curves_csv", "nm_comments_crlf.csv",
        "# made by hand\r\nWavelength (nm),\"soil, dry\",b\r\n400,0.1,0.2\r\n\r\n500,0.3,0.4\r\n")


def parse_ems(text):
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    count, weights, rest = lines[0], lines[1:92], lines[92:]
    curves, layout = [], None
    for l in rest:
        parts = l.split()
        if len(parts) == 1 and parts[0] != "CURVE_END":
            layout = parts[0] if parts[0] == "CURVE_BEGIN" else "index"
            curves.append([])
        elif len(parts) == 2:
            curves[-1].append(parts)
    return weights, curves, layout


def ems_seeds():
    base = os.path.join(ROOT, "data", "dirsig")
    for name in sorted(os.listdir(base)):
        if not name.endswith(".ems"):
            continue
        with open(os.path.join(base, name)) as f:
            weights, curves, layout = parse_ems(f.read())
        curves = curves[:3]
        out = [str(len(curves))] + weights
        for k, c in enumerate(curves):
            out.append("CURVE_BEGIN" if layout == "CURVE_BEGIN" else str(k))
            out += ["\t".join(r) if layout == "CURVE_BEGIN" else " ".join(r) for r in c[:12]]
        put("curves_ems", name, "\n".join(out) + "\n")


def usgs_seeds():
    base = os.path.join(ROOT, "tests", "fixtures", "curves", "usgs")
    rec = wl = None
    for name in os.listdir(base):
        with open(os.path.join(base, name)) as f:
            lines = f.read().splitlines()
        if "Wavelengths" in name:
            wl = lines
        else:
            rec = lines
    for n in (8, 40):
        r = "\n".join(rec[: n + 1]) + "\n"
        w = "\n".join(wl[: n + 1]) + "\n"
        put("curves_usgs", f"first_{n}_channels", r + "\0" + w)
    # A record whose middle channels are deleted too, in nanometres.
    r = rec[:1] + ["0.05", "-1.23e34", "0.06", "0.07"]
    w = ["splib07a Record=1: Wavelengths nanometers", "350", "351", "352", "353"]
    put("curves_usgs", "deleted_nm", "\n".join(r) + "\n\0" + "\n".join(w) + "\n")


# ---------------------------------------------------------------- images


def read_png_gray8(path):
    """Decode an 8-bit grayscale, non-interlaced PNG (what data/textures holds)."""
    with open(path, "rb") as f:
        b = f.read()
    pos, idat, w, h = 8, b"", 0, 0
    while pos < len(b):
        (n,) = struct.unpack(">I", b[pos : pos + 4])
        kind, body = b[pos + 4 : pos + 8], b[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, color, interlace) == (8, 0, 0), path
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    rows, prev = [], bytearray(w)
    for r in range(h):
        ft, line = raw[r * (w + 1)], bytearray(raw[r * (w + 1) + 1 : (r + 1) * (w + 1)])
        for i in range(w):
            a = line[i - 1] if i else 0
            up, c = prev[i], prev[i - 1] if i else 0
            if ft == 1:
                line[i] = (line[i] + a) & 255
            elif ft == 2:
                line[i] = (line[i] + up) & 255
            elif ft == 3:
                line[i] = (line[i] + (a + up) // 2) & 255
            elif ft == 4:
                p = a + up - c
                pa, pb, pc = abs(p - a), abs(p - up), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (up if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, rows


def crops(size=16):
    base = os.path.join(ROOT, "data", "textures")
    out = {}
    for name in sorted(os.listdir(base)):
        if name.endswith(".png"):
            w, h, rows = read_png_gray8(os.path.join(base, name))
            y0, x0 = h // 3, w // 3
            out[name[:-4]] = [list(rows[y0 + r][x0 : x0 + size]) for r in range(size)]
    return out


def png(w, h, color, depth, rows, extra=b""):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    raw = b"".join(b"\0" + r for r in rows)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color, 0, 0, 0))
        + extra
        + chunk(b"IDAT", zlib.compress(raw, 9))
        + chunk(b"IEND", b"")
    )


def png_seeds(tex):
    for name, px in tex.items():
        n = len(px)
        put("raster_png", f"{name}_gray8.png", png(n, n, 0, 8, [bytes(r) for r in px]))
    px = tex["brick"]
    n = len(px)
    wide = [b"".join(struct.pack(">H", v << 8 | (255 - v)) for v in r) for r in px]
    put("raster_png", "gray16.png", png(n, n, 0, 16, wide))
    rgb = [bytes(c for v in r for c in (v, 255 - v, v // 2)) for r in px]
    put("raster_png", "rgb8.png", png(n, n, 2, 8, rgb))
    ga = [bytes(c for v in r for c in (v, 200)) for r in px]
    put("raster_png", "gray_alpha8.png", png(n, n, 4, 8, ga))
    rgba16 = [b"".join(struct.pack(">HHHH", v * 257, 0, 65535 - v, 1000) for v in r) for r in px[:4]]
    put("raster_png", "rgba16.png", png(n, 4, 6, 16, rgba16))
    pal = b"".join(bytes((i, i, i)) for i in range(256))
    plte = struct.pack(">I", len(pal)) + b"PLTE" + pal + struct.pack(">I", zlib.crc32(b"PLTE" + pal))
    put("raster_png", "palette8.png", png(n, n, 3, 8, [bytes(r) for r in px], plte))
    bits = [bytes(sum(((r[8 * k + j] > 128) << (7 - j)) for j in range(8)) for k in range(n // 8)) for r in px]
    put("raster_png", "gray1.png", png(n, n, 0, 1, bits))


def pgm_seeds(tex):
    px = tex["gravel"]
    n = len(px)
    flat = [v for r in px for v in r]
    put("raster_pgm", "p5_8bit.pgm", f"P5\n{n} {n}\n255\n".encode() + bytes(flat))
    wide = b"".join(struct.pack(">H", v * 200) for v in flat)
    put("raster_pgm", "p5_16bit.pgm", f"P5 {n} {n} 65535\n".encode() + wide)
    text = "\n".join(" ".join(str(v) for v in r) for r in px[:6])
    put("raster_pgm", "p2_comments.pgm", f"P2\n# gravel crop\n{n} 6\n# maxval next\n255\n{text}\n")


def tiff(w, h, planes, bits, fmt, photometric, tile=None, planar=False, deflate=False, big=False):
    """A one-image TIFF; `planes` are lists of numbers (one list per sample of a pixel)."""
    e = ">" if big else "<"
    code = {8: "B", 16: "H", 32: "f" if fmt == 3 else "I"}[bits]
    spp = len(planes)

    def pack(vals):
        return struct.pack(e + code * len(vals), *vals)

    def region(x0, y0, cw, ch, sample_list):
        vals = []
        for y in range(y0, y0 + ch):
            for x in range(x0, x0 + cw):
                inside = x < w and y < h
                for p in sample_list:
                    vals.append(planes[p][y * w + x] if inside else 0)
        return pack(vals)

    groups = [[p] for p in range(spp)] if planar else [list(range(spp))]
    chunks = []
    for g in groups:
        if tile:
            for ty in range(0, h, tile):
                for tx in range(0, w, tile):
                    chunks.append(region(tx, ty, tile, tile, g))
        else:
            rows = 4
            for y in range(0, h, rows):
                chunks.append(region(0, y, w, min(rows, h - y), g))
    if deflate:
        chunks = [zlib.compress(c) for c in chunks]
    body, offsets, pos = b"", [], 8
    for c in chunks:
        offsets.append(pos)
        body += c
        pos += len(c)
    tags = [
        (256, 4, [w]), (257, 4, [h]), (258, 3, [bits] * spp), (259, 3, [8 if deflate else 1]),
        (262, 3, [photometric]), (277, 3, [spp]), (284, 3, [2 if planar else 1]),
        (339, 3, [fmt] * spp),
    ]
    if tile:
        tags += [(322, 3, [tile]), (323, 3, [tile]), (324, 4, offsets), (325, 4, [len(c) for c in chunks])]
    else:
        tags += [(273, 4, offsets), (278, 3, [4]), (279, 4, [len(c) for c in chunks])]
    tags.sort()
    ifd_at = pos
    extra_at = ifd_at + 2 + 12 * len(tags) + 4
    ifd, extra = struct.pack(e + "H", len(tags)), b""
    for tag, typ, vals in tags:
        size = {3: 2, 4: 4}[typ]
        data = struct.pack(e + ("H" if typ == 3 else "I") * len(vals), *vals)
        if len(data) <= 4:
            ifd += struct.pack(e + "HHI", tag, typ, len(vals)) + data.ljust(4, b"\0")
        else:
            ifd += struct.pack(e + "HHII", tag, typ, len(vals), extra_at + len(extra))
            extra += data
    ifd += struct.pack(e + "I", 0)
    head = (b"MM\0*" if big else b"II*\0") + struct.pack(e + "I", ifd_at)
    return head + body + ifd + extra


def tiff_seeds(tex):
    px = tex["grass"]
    n = len(px)
    flat = [v for r in px for v in r]
    put("raster_tiff", "gray8_strips.tif", tiff(n, n, [flat], 8, 1, 1))
    put("raster_tiff", "gray16_be.tif", tiff(n, n, [[v * 257 for v in flat]], 16, 1, 1, big=True))
    put("raster_tiff", "float32.tif", tiff(n, n, [[v / 255 for v in flat]], 32, 3, 1))
    rgb = [flat, [255 - v for v in flat], [v // 2 for v in flat]]
    put("raster_tiff", "rgb8_chunky.tif", tiff(n, n, rgb, 8, 1, 2))
    put("raster_tiff", "rgb8_planar.tif", tiff(n, n, rgb, 8, 1, 2, planar=True))
    w, h = 20, 18  # 2×2 tiles of 16, padded at the right and bottom
    sub = [px[r % n][c % n] ^ (r // n) for r in range(h) for c in range(w)]
    put("raster_tiff", "gray8_tiled_padded.tif", tiff(w, h, [sub], 8, 1, 1, tile=16))
    put("raster_tiff", "gray8_deflate.tif", tiff(n, n, [flat], 8, 1, 1, deflate=True))


# ---------------------------------------------------------------- ENVI


def envi_header(s, l, b, dt, il, order=0, offset=0, extra=""):
    return (
        f"ENVI\ndescription = {{fuzz seed}}\nsamples = {s}\nlines = {l}\nbands = {b}\n"
        f"header offset = {offset}\nfile type = ENVI Standard\ndata type = {dt}\n"
        f"interleave = {il}\nbyte order = {order}\n{extra}"
    )


def envi_seeds(tex):
    s, l, b = 4, 3, 2
    cube = [[[tex["brick"][y][x] + 40 * k for k in range(b)] for x in range(s)] for y in range(l)]

    def order(il):
        if il == "bip":
            return [cube[y][x][k] for y in range(l) for x in range(s) for k in range(b)]
        if il == "bil":
            return [cube[y][x][k] for y in range(l) for k in range(b) for x in range(s)]
        return [cube[y][x][k] for k in range(b) for y in range(l) for x in range(s)]

    spectral = (
        "wavelength units = Micrometers\nwavelength = {0.55, 0.86}\nfwhm = {0.03, 0.04}\n"
        "band names = {green, nir}\n"
    )
    types = [(1, "B", "<"), (2, "h", ">"), (4, "f", "<"), (5, "d", ">"), (12, "H", "<")]
    for il in ("bsq", "bil", "bip"):
        for dt, code, e in types:
            vals = order(il)
            if dt in (4, 5):
                vals = [v / 255 for v in vals]
            offset = 3 if dt == 2 else 0
            data = b"\x07" * offset + struct.pack(e + code * len(vals), *vals)
            hdr = envi_header(s, l, b, dt, il, 1 if e == ">" else 0, offset, spectral)
            put("envi_image", f"{il}_type{dt}", hdr.encode() + b"\0" + data)
            put("envi_header", f"{il}_type{dt}.hdr", hdr)

    # A spectral library of real earthlib asphalt spectra (first bands, first curves).
    with open(os.path.join(ROOT, "data", "spectra", "earthlib", "built_asphalt.csv")) as f:
        rows = [r.split(",") for r in f.read().splitlines()]
    names, rows = rows[0][1:4], rows[1:13]
    wl = [r[0] for r in rows]
    for dt, code, e, unit in ((4, "f", "<", "Micrometers"), (5, "d", ">", "Nanometers")):
        wls = wl if unit == "Micrometers" else [str(round(float(w) * 1000)) for w in wl]
        hdr = (
            f"ENVI\ndescription = {{earthlib asphalt}}\nsamples = {len(wl)}\nlines = {len(names)}\n"
            f"bands = 1\nheader offset = 0\nfile type = ENVI Spectral Library\ndata type = {dt}\n"
            f"interleave = bsq\nbyte order = {1 if e == '>' else 0}\nwavelength units = {unit}\n"
            f"wavelength = {{{', '.join(wls)}}}\nspectra names = {{{', '.join(names)}}}\n"
        )
        vals = [float(r[1 + c]) for c in range(len(names)) for r in rows]
        data = struct.pack(e + code * len(vals), *vals)
        put("envi_sli", f"asphalt_type{dt}", hdr.encode() + b"\0" + data)
        put("envi_header", f"asphalt_type{dt}.hdr", hdr)


# ---------------------------------------------------------------- scenes and meshes

SCENE_ASSETS = {
    ".csv": ["sand.csv", "marsh.csv"],
    ".ems": ["water.ems"],
    ".sli": ["sand.csv"],
    ".txt": ["marsh.csv"],
    ".png": ["classes.png", "grass.png", "gravel.png", "net.png", "dem.png", "mix.png", "index.png"],
    ".pgm": ["dem.png"],
    ".tif": ["dem.png"],
    ".obj": ["globe.obj", "pole.obj"],
}


# Real files the seed scenes name, and their cut-down stand-ins in scene_assets.
RENAME = {
    "demo_net.png": "net.png",
    "bahamas_classes.png": "classes.png",
    "demo_dem.png": "dem.png",
    "aerial_landsat7_bahamas_gray.png": "dem.png",
    "brick.png": "grass.png",
    "globe_uv_sphere.obj": "globe.obj",
    "muddy_water.ems": "water.ems",
}


def to_assets(text):
    """Point every quoted file path of a scene at a scene_assets file of the same kind, and make
    images 16 pixels a side (the target traces 16 pixels whatever the size; loading is cheaper)."""
    counter = {}

    def swap(m):
        ext = os.path.splitext(m.group(1))[1].lower()
        names = SCENE_ASSETS.get(ext)
        if not names:
            return m.group(0)
        k = counter.get(ext, 0)
        counter[ext] = k + 1
        base = os.path.basename(m.group(1))
        name = RENAME.get(base) or (base if base in names else names[k % len(names)])
        return '"' + name + '"'

    text = re.sub(r'"([^"\n]*\.[A-Za-z]{3})"', swap, text)
    text = re.sub(r"(?m)^(width|height)\s*=\s*\d+", r"\1 = 16", text)
    # The target skips inputs with '/' or '\\' (paths stay in the asset folder): comments lose theirs.
    return text.replace("/", " ").replace("\\", " ")


def scene_seeds():
    with open(os.path.join(ROOT, "demo", "demo.toml")) as f:
        demo = f.read()
    # The 8×8 DEM crop spans the demo's 512 m with 64 m cells.
    demo = to_assets(demo).replace('dem = "dem.png"', 'dem = "dem.png"').replace(
        "cell_size = 4.0", "cell_size = 64.0"
    )
    # 40 bands instead of 199: under the sanitizers a load must stay well below the 1 s timeout.
    demo = demo.replace("step = 0.01", "step = 0.05")
    put("scene_toml", "demo", demo)
    with open(os.path.join(ROOT, "docs", "scene-format.md")) as f:
        doc = f.read()
    for k, block in enumerate(re.findall(r"```toml\n(.*?)```", doc, re.S)):
        put("scene_toml", f"docs_{k}", to_assets(block))
    with open(os.path.join(ROOT, "tests", "scene_file.rs")) as f:
        tests = f.read()
    consts = dict(re.findall(r'const ([A-Z]+): &str =\s*"((?:[^"\\]|\\.)*)";', tests))
    for k, block in enumerate(re.findall(r'r#"(.*?)"#', tests, re.S)):
        if "[sensor]" in block or "[camera]" in block:
            put("scene_toml", f"test_{k}", to_assets(block))
    parts = {n: v.encode().decode("unicode_escape") for n, v in consts.items()}
    if {"SENSOR", "CAMERA", "GRASS", "PLANE"} <= parts.keys():
        base = [parts["SENSOR"], parts["CAMERA"], parts["GRASS"], parts["PLANE"]]
        put("scene_toml", "test_parts", to_assets("\n".join(base)))
    sensor_cam = (
        '[sensor]\nbands = "bands.csv"\n\n[camera]\nkind = "orthographic"\ncentre = [0.0, 0.0]\n'
        "gsd = 1.0\nwidth = 4\nheight = 4\naltitude = 100\n\n"
    )
    put(
        "scene_toml",
        "uv_globe_material_map",
        sensor_cam
        + '[[material]]\nname = "globe"\ncurves = "marsh.csv"\nmaps = ["skin"]\n\n'
        '[[material]]\nname = "water"\ncurves = "water.ems"\n\n'
        '[[map]]\nname = "skin"\ntype = "material"\nimage = "classes.png"\n'
        'projector = { type = "uv" }\nlut = [{ dc = 0, material = "water" }, '
        '{ dc = 85, material = "globe" }, { dc = 170, material = "null" }]\n\n'
        '[[object]]\nkind = "mesh"\nfile = "globe.obj"\nscale = 1e-9\nmaterial = "globe"\n',
    )
    put(
        "scene_toml",
        "mixture_on_plane",
        sensor_cam
        + '[[material]]\nname = "a"\ncurves = "sand.csv"\nexpand = 5\nexpand_seed = 3\n'
        'maps = ["mix"]\n\n[[material]]\nname = "b"\ncurves = ["marsh.csv", "sand.csv"]\n\n'
        '[[map]]\nname = "mix"\ntype = "mixture"\nimage = "mix.png"\nsampling = "bilinear"\n'
        'materials = ["a", "b", "a"]\nprojector = { type = "drape", insert = [-8.0, 8.0], gsd = 1.0 }\n\n'
        '[[map]]\nname = "pick"\ntype = "curve"\nimage = "index.png"\nattach_to = ["b"]\n'
        'projector = { type = "drape", insert = [-8.0, 8.0], gsd = 2.0, extend = "repeat" }\n\n'
        '[[object]]\nkind = "plane"\nsize = 20.0\nmaterial = "a"\n\n'
        "[render]\nrays_per_pixel = 2\nseed = 9\nthreads = 1\n\n"
        "[illumination]\nsun_zenith = 30\nsun_azimuth = 200\n",
    )
    put(
        "scene_toml",
        "pinhole_heightfield",
        '[sensor]\nwavelengths = [0.45, "550nm", 0.65, 1.6]\nfwhm = ["20nm", 0.02, 0.02, 0.05]\n\n'
        '[camera]\nkind = "pinhole"\nposition = [16.0, -40.0, 60.0]\nlook_at = [16.0, 16.0, 0.0]\n'
        "up = [0.0, 0.0, 1.0]\nfov = 40\nwidth = 6\nheight = 4\n\n"
        '[[material]]\nname = "soil"\ncurves = "sand.csv"\nscale = 1.0\n\n'
        '[[object]]\nkind = "heightfield"\ndem = "dem.png"\nband = 1\ncell_size = [4.0, 4.0]\n'
        "height_scale = 0.05\nheight_offset = -1\nnodata = 0\nmaterial = \"soil\"\n"
        "rotate = [0, 0, 15]\ntranslate = [1, 2, 3]\n",
    )


OBJ_SEEDS = {
    "triangle": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "quad_uv_normals": "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n",
    "normals_only": "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    "negative_indices": "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 1\nvt 0 0\nvt 1 1 0\nf -4/-2 -3/-1 -2/-1\nf -4 -2 -1\n",
    "ngon_groups": "o thing\ng side\nv 1 0 0\nv 0.5 0.87 0\nv -0.5 0.87 0\nv -1 0 0\nv -0.5 -0.87 0\n"
    "v 0.5 -0.87 0\nv 0 0 2 1.0 0.5 0.5\nusemtl roof\nf 1 2 3 4 5 6\nusemtl wall # a comment\n"
    "s off\nf 1 2 7\nf 2 3 7\nusemtl roof\nf 3 4 7\nmtllib none.mtl\n",
    "degenerate_and_shared": "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 2 5\n"
    "f 2 5 4\nf 1 5 4\nf 1 1 2\n",
    "far_off": "v 500000.25 4100000.5 12\nv 500010.25 4100000.5 12\nv 500000.25 4100010.5 13\n"
    "v 500010.25 4100010.5 14\nf 1 2 3\nf 2 4 3\n",
    "tiny_and_huge": "v 0 0 0\nv 1e-30 0 0\nv 0 1e-30 0\nv 1e30 0 0\nv 0 1e30 0\nv 0 0 1e30\n"
    "f 1 2 3\nf 4 5 6\nf 1 4 5\n",
    "stacked": "".join(f"v 0 0 {z}\nv 1 0 {z}\nv 0 1 {z}\n" for z in range(6))
    + "".join(f"f {3*k+1} {3*k+2} {3*k+3}\n" for k in range(6)),
}


def obj_seeds():
    for name in ("globe.obj", "pole.obj"):
        with open(os.path.join(ROOT, "fuzz", "scene_assets", name)) as f:
            put("obj_mesh", name[:-4], f.read())
    for name, text in OBJ_SEEDS.items():
        put("obj_mesh", name, text)


def main():
    csv_seeds()
    ems_seeds()
    usgs_seeds()
    tex = crops()
    png_seeds(tex)
    pgm_seeds(tex)
    tiff_seeds(tex)
    envi_seeds(tex)
    scene_seeds()
    obj_seeds()
    for t in sorted(os.listdir(OUT)):
        files = os.listdir(os.path.join(OUT, t))
        print(f"{t}: {len(files)} seeds", file=sys.stderr)


if __name__ == "__main__":
    main()
