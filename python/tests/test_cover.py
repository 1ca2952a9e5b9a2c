"""Covers checked independently with NumPy: every vertex covered, every
centre inside; trimesh input; verify(); robots."""

from __future__ import annotations

import numpy as np
import pytest

import ballcover
from conftest import assert_valid_cover, data_dir, mesh_path

MESHES = [
    "organic/bunny_closed_1839v.obj",
    "organic/decimated_knight_502v.off",
    "genus/torus_576v.ply",
    "thin/tube_60v.obj",
    "cad/plate_holes_g5.stl",
    "multibody/duck_vhacd_5hulls.obj",
]


@pytest.mark.parametrize("relative", MESHES)
def test_every_vertex_covered_and_every_centre_inside(relative):
    v, f = ballcover.load(mesh_path(relative))
    r = ballcover.cover(v, f, offset="2%", metrics=False)
    assert r.centers.dtype == np.float64 and r.radii.dtype == np.float64
    assert r.centers.shape == (len(r), 3) and r.radii.shape == (len(r),)
    assert 1 <= r.lower_bound <= len(r)
    assert len(r) < len(v)
    assert_valid_cover(v, f, r.centers, r.radii)


def test_the_independent_check_can_fail():
    """The NumPy checks catch an uncovered vertex and an outside centre."""
    v, f = ballcover.load(mesh_path("genus/torus_576v.ply"))
    r = ballcover.cover(v, f, offset="3%", metrics=False)
    with pytest.raises(AssertionError, match="outside every ball"):
        assert_valid_cover(v, f, r.centers, r.radii * 0.5)
    c = r.centers.copy()
    c[0] = v.max(0) + 1.0
    with pytest.raises(AssertionError, match="centres outside"):
        assert_valid_cover(v, f, c, r.radii + 10.0)


def test_surface_cover_holds_every_triangle():
    v, f = ballcover.load(mesh_path("organic/decimated_knight_502v.off"))
    r = ballcover.cover(v, f, cover="surface", offset="2%")
    sampling = r.report["sampling"]
    assert sampling["added"] > 0 and sampling["spacing"] > 0
    # Points spread over every triangle (a barycentric grid, corners
    # included), each in some ball: plain NumPy, no ballcover code.
    k = 12
    i, j = np.meshgrid(np.arange(k + 1), np.arange(k + 1))
    keep = i + j <= k
    u, w = i[keep] / k, j[keep] / k
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    pts = (a[:, None, :] + u[None, :, None] * (b - a)[:, None, :]
           + w[None, :, None] * (c - a)[:, None, :]).reshape(-1, 3)
    covered = np.zeros(len(pts), bool)
    for x, rad in zip(r.centers, r.radii):
        covered |= np.linalg.norm(pts - x, axis=1) <= rad * (1 + 1e-12)
    assert covered.all(), f"{(~covered).sum()} surface points outside every ball"
    # The certified check, cutting the triangles as the sampling did.
    assert ballcover.verify(v, f, r.centers, r.radii, cover="surface",
                            spacing=sampling["spacing"])["valid"]
    # Without the spacing, the midpoint splitting still certifies it or
    # says it could not: it never calls a covered surface bare.
    plain = ballcover.verify(v, f, r.centers, r.radii, cover="surface")
    assert plain["verdict"]["surface_check"]["uncovered"] == 0


def test_tightening_stages_follow_shrink_and_fit():
    """The surface cover's tightening is reported stage by stage; fit=False
    keeps the poles, shrink=False the paper's balls; each is certified."""
    v, f = ballcover.load(mesh_path("organic/decimated_knight_502v.off"))
    runs = {
        (s, ft): ballcover.cover(v, f, cover="surface", offset="4%", shrink=s, fit=ft)
        for s, ft in [(True, True), (True, False), (False, True)]
    }
    full, kept, plain = runs[(True, True)], runs[(True, False)], runs[(False, True)]
    assert full.report["fit"] is not None and full.report["descent"] is not None
    assert full.report["united"] is not None
    assert kept.report["fit"] is None and kept.report["descent"] is None
    assert kept.report["shrink"] is not None and kept.report["united"] is not None
    for key in ["fit", "shrink", "united", "descent"]:
        assert plain.report[key] is None
    # Without fitting the centres are the paper's poles: a subset of the
    # untightened run's at the same offset, no ball larger.
    by_centre = {tuple(c): r for c, r in zip(plain.centers, plain.radii)}
    for c, r in zip(kept.centers, kept.radii):
        assert r <= by_centre[tuple(c)]
    for r in runs.values():
        assert ballcover.verify(v, f, r.centers, r.radii, cover="surface",
                                spacing=r.report["sampling"]["spacing"])["valid"]
    assert full.report["quality"]["excess_volume"] <= plain.report["quality"]["excess_volume"]


def test_count_meets_the_budget_and_reports_the_search():
    v, f = ballcover.load(mesh_path("organic/bunny_closed_1839v.obj"))
    r = ballcover.cover(v, f, count=40, metrics=False)
    assert len(r) <= 40
    assert r.report["count_search"]["target"] == 40
    with pytest.raises(ballcover.SettingsError, match="cannot go together"):
        ballcover.cover(v, f, count=40, offset="1%")


def test_verify_says_when_balls_do_not_cover():
    v, f = ballcover.load(mesh_path("genus/torus_576v.ply"))
    r = ballcover.cover(v, f, offset="3%", metrics=False)
    good = ballcover.verify(v, f, r.centers, r.radii)
    assert good["valid"] and good["coverage"]["uncovered"] == 0
    shrunk = ballcover.verify(v, f, r.centers, r.radii * 0.5)
    assert not shrunk["valid"] and shrunk["coverage"]["uncovered"] > 0


def test_trimesh_input():
    import trimesh  # a declared test dependency (CI installs it): missing, the test fails
    path = mesh_path("organic/bunny_closed_1839v.obj")
    v, f = ballcover.load(path)
    # The same arrays as a Trimesh give the same balls.
    tm = trimesh.Trimesh(vertices=v, faces=f, process=False)
    a = ballcover.cover(v, f, metrics=False)
    b = ballcover.cover(tm, metrics=False)
    assert np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)
    assert b.source == "<Trimesh>"
    # trimesh's own reading of an STL (its welding and order) gives a valid cover.
    stl = trimesh.load(mesh_path("cad/plate_holes_g5.stl"), force="mesh")
    r = ballcover.cover(stl, offset="2%", metrics=False)
    assert_valid_cover(stl.vertices, stl.faces, r.centers, r.radii)
    assert ballcover.check(stl)["accepted"]
    assert ballcover.verify(stl, None, r.centers, r.radii)["valid"]


def test_welding_and_unreferenced_vertices_as_from_a_file():
    """Arrays get what a file gets: identical positions welded, unreferenced
    vertices dropped (so they need no ball)."""
    v, f = ballcover.load(mesh_path("genus/torus_576v.ply"))
    a = ballcover.cover(v, f, offset="3%", metrics=False)
    # Every triangle with its own three corners (as STL stores them), plus
    # a stray vertex far away.
    soup = np.vstack([v[f].reshape(-1, 3), [[1e3, 1e3, 1e3]]])
    b = ballcover.cover(soup, np.arange(3 * len(f)).reshape(-1, 3), offset="3%", metrics=False)
    assert b.report["points"] == len(v)
    assert len(b) == len(a)


def test_robot_per_link_arrays(tmp_path):
    robots = data_dir() / ".." / "robots"
    urdf = robots / "example-robot-data/robots/panda_description/urdf/panda.urdf"
    assert urdf.is_file(), f"shared robots not found at {robots}"
    r = ballcover.robot(
        urdf, offset="5mm", package={"example-robot-data": robots / "example-robot-data"},
        output=tmp_path,
    )
    assert len(r.links) == 13
    covered = {k: b for k, b in r.links.items() if len(b)}
    assert len(covered) == 11
    for name, b in covered.items():
        assert b.centers.shape == (len(b), 3) and b.radii.shape == (len(b),)
        assert np.all(b.radii >= 0.005)
    assert r.total_balls == sum(len(l["balls"]) for l in r.report["links"])
    assert (tmp_path / "collision_spheres.yml").is_file() and len(r.files) == 5
    with pytest.raises(ballcover.ReadError, match="example-robot-data"):
        ballcover.robot(urdf, offset="5mm")  # package:// unresolved
    budget = ballcover.robot(
        urdf, count=100, package={"example-robot-data": robots / "example-robot-data"}
    )
    assert budget.total_balls <= 100
