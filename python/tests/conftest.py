"""Shared fixtures: the shared meshes (``BALLCOVER_DATA``, as the Rust tests
read them, default ``../shared/data/meshes`` beside the repository), the
built ``ballcover`` binary (``BALLCOVER_BIN``, default
``target/release/ballcover``), and independent NumPy checks of a cover.

A missing folder or binary fails the tests that need it with a message
saying how to set it: they never pass or skip silently."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


def data_dir() -> Path:
    d = Path(os.environ.get("BALLCOVER_DATA", REPO / ".." / "shared" / "data" / "meshes"))
    if not (d / "MANIFEST.md").is_file():
        pytest.fail(
            f"test meshes not found: {d} has no MANIFEST.md. Set "
            "BALLCOVER_DATA=/path/to/shared/data/meshes (the folder with MANIFEST.md)."
        )
    return d


def mesh_path(relative: str) -> Path:
    p = data_dir() / relative
    assert p.is_file(), f"test mesh {p} is missing from the data folder"
    return p


@pytest.fixture(scope="session")
def cli() -> Path:
    b = Path(os.environ.get("BALLCOVER_BIN", REPO / "target" / "release" / "ballcover"))
    if not b.is_file():
        pytest.fail(
            f"the ballcover binary is not at {b}: build it (`cargo build --release`) or set "
            "BALLCOVER_BIN=/path/to/ballcover"
        )
    return b


def winding_numbers(vertices: np.ndarray, faces: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The generalized winding number of the triangle mesh at each point:
    the sum of the triangles' signed solid angles over 4 pi (van Oosterom and
    Strackee), in plain NumPy. 1 inside a closed outward surface, 0 outside;
    shares nothing with ballcover's own inside tests."""
    tri = vertices[faces]  # (m, 3, 3)
    w = np.empty(len(points))
    for i, p in enumerate(points):
        a, b, c = (tri[:, k, :] - p for k in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (
            la * lb * lc
            + np.einsum("ij,ij->i", a, b) * lc
            + np.einsum("ij,ij->i", b, c) * la
            + np.einsum("ij,ij->i", c, a) * lb
        )
        w[i] = np.arctan2(det, den).sum() * 2.0 / (4.0 * np.pi)
    return w


def assert_valid_cover(vertices, faces, centers, radii) -> None:
    """Every vertex in some ball, and every centre inside the mesh (winding
    number at least 1/2) or on its surface (a ball left at its vertex, for
    a point without a pole), checked with NumPy alone."""
    v = np.asarray(vertices, dtype=float)
    c = np.asarray(centers, dtype=float)
    r = np.asarray(radii, dtype=float)
    assert c.ndim == 2 and c.shape[1] == 3 and r.shape == (len(c),)
    assert np.isfinite(c).all() and (r > 0).all()
    diag = np.linalg.norm(v.max(0) - v.min(0))
    # Distance of each vertex beyond each ball's surface; the nearest ball
    # in blocks, to keep memory small.
    worst = -np.inf
    for s in range(0, len(v), 2048):
        d = np.linalg.norm(v[s : s + 2048, None, :] - c[None, :, :], axis=2) - r[None, :]
        worst = max(worst, d.min(axis=1).max())
    assert worst <= 1e-9 * diag, f"a vertex is {worst} outside every ball"
    w = winding_numbers(v, np.asarray(faces), c)
    nearest = np.array([np.linalg.norm(v - x, axis=1).min() for x in c])
    on_surface = nearest <= 1e-9 * diag
    outside = (w < 0.5) & ~on_surface
    assert not outside.any(), (
        f"{outside.sum()} centres outside: first ball {np.argmax(outside)} at "
        f"{c[np.argmax(outside)]} with winding number {w[np.argmax(outside)]}"
    )
