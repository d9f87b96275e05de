"""Shared fixtures: the repository's demo scene, made small so each render takes a moment."""

import os
from pathlib import Path

import pytest

import mottle

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "demo" / "demo.toml"
#: A window of the demo small enough for tests, odd-sized so tiles do not divide it evenly.
SMALL = {"camera.width": 45, "camera.height": 38}


@pytest.fixture(scope="session")
def demo_path() -> Path:
    return DEMO


@pytest.fixture(scope="session")
def small_scene() -> mottle.Scene:
    return mottle.Scene.load(DEMO).replace(SMALL)


@pytest.fixture(scope="session")
def small_render(small_scene):
    return small_scene.render()


@pytest.fixture(scope="session")
def mottle_bin() -> Path:
    """The CLI built from this repository (`cargo build --release`), or $MOTTLE_BIN."""
    path = Path(os.environ.get("MOTTLE_BIN", REPO / "target" / "release" / "mottle"))
    assert path.is_file(), f"{path}: no mottle binary: run `cargo build --release` or set MOTTLE_BIN"
    return path
