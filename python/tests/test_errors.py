"""Bad input raises the right exception with the library's message and
location; no input crashes the interpreter."""

from __future__ import annotations

import numpy as np
import pytest

import ballcover
from conftest import mesh_path


@pytest.fixture(scope="module")
def tet():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


def test_the_tetrahedron_is_fine(tet):
    r = ballcover.cover(*tet, offset="10%", metrics=False)
    assert len(r) >= 1 and ballcover.check(*tet)["accepted"]


@pytest.mark.parametrize(
    "vertices,faces,message",
    [
        (np.zeros((4, 2)), None, r"vertices: expected shape \(n, 3\), got \(4, 2\)"),
        (np.zeros(12), None, r"vertices: expected shape \(n, 3\), got \(12,\)"),
        (None, np.zeros((4, 4), dtype=int), r"faces: expected shape \(m, 3\)"),
        (None, np.array([[0, 2, 1], [0, 1, 4], [0, 3, 2], [1, 2, 3]]), r"faces\[1, 2\] = 4 is out of range: there are 4 vertices"),
        (None, np.array([[0, 2, 1], [0, 1, -1], [0, 3, 2], [1, 2, 3]]), r"faces\[1, 2\] = -1 is out of range"),
        (None, np.array([[0, 2, 1], [0, 1, 3.5], [0, 3, 2], [1, 2, 3]]), r"faces\[1, 2\] = 3.5 is not a whole number"),
        (None, np.array([[0, 2, 1], [0, 1, np.nan], [0, 3, 2], [1, 2, 3]]), r"faces\[1, 2\] = nan is not a whole number"),
        (None, np.array([[0, 2, 1], [0, 1, 2**63 + 5], [0, 3, 2], [1, 2, 3]], dtype=np.uint64), "out of range"),
        (None, np.ones((4, 3), dtype=bool), "expected integer vertex indices, got dtype bool"),
        (np.array([["a", "b", "c"]] * 4), None, "expected real numbers, got dtype <U1"),
        (np.full((4, 3), 1 + 2j), None, "expected real numbers, got dtype complex128"),
        ([[0, 0, 0], [1, 0]], None, "cannot be read as an array"),
        (np.zeros((0, 3)), np.zeros((0, 3), dtype=int), "no faces"),
    ],
)
def test_bad_arrays_raise_mesh_error(tet, vertices, faces, message):
    v = tet[0] if vertices is None else vertices
    f = tet[1] if faces is None else faces
    with pytest.raises(ballcover.MeshError, match=message) as e:
        ballcover.cover(v, f)
    assert isinstance(e.value, ValueError) and isinstance(e.value, ballcover.BallcoverError)
    # check() raises the same for arrays that are not a mesh (a refused
    # mesh is a report there, below).
    if "no faces" not in message:
        with pytest.raises(ballcover.MeshError, match=message):
            ballcover.check(v, f)


def test_nan_coordinate_is_refused_with_its_vertex(tet):
    v = tet[0].copy()
    v[2, 1] = np.nan
    with pytest.raises(ballcover.MeshError, match=r"vertex 2 has coordinates \(0, NaN, 0\)") as e:
        ballcover.cover(v, tet[1])
    assert e.value.report["accepted"] is False
    assert any(d["kind"] == "non_finite_coordinate" for d in e.value.report["defects"])
    assert ballcover.check(v, tet[1])["accepted"] is False


def test_non_contiguous_and_other_dtypes_are_converted():
    v, f = ballcover.load(mesh_path("genus/torus_576v.ply"))
    a = ballcover.cover(v, f, offset="3%", metrics=False)
    # Fortran order, a strided view, int32 faces, lists.
    wide = np.zeros((len(v), 6))
    wide[:, ::2] = v
    assert not wide[:, ::2].flags.c_contiguous
    for vv, ff in [
        (np.asfortranarray(v), f.astype(np.int32)),
        (wide[:, ::2], np.asfortranarray(f.astype(np.uint32))),
        (v.tolist(), f.tolist()),
        (v, f.astype(np.float64)),
    ]:
        b = ballcover.cover(vv, ff, offset="3%", metrics=False)
        assert np.array_equal(a.centers, b.centers) and np.array_equal(a.radii, b.radii)


def test_refused_mesh_carries_the_report_and_the_location():
    v, f = ballcover.load(mesh_path("broken/cow_nonmanifold_edge.off"))
    with pytest.raises(ballcover.MeshError, match="is not one closed, manifold, outward shell") as e:
        ballcover.cover(v, f, inside="exact")
    assert "first at edge" in str(e.value) or "first at" in str(e.value)
    assert e.value.report["accepted"] is False and e.value.report["defects"]
    # The default takes it by the winding number.
    assert len(ballcover.cover(v, f, metrics=False)) > 0


def test_read_errors_name_the_file_and_line(tmp_path):
    with pytest.raises(ballcover.ReadError, match="cannot read") as e:
        ballcover.load(tmp_path / "missing.obj")
    assert isinstance(e.value, OSError)
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 zero\nf 1 2 3\n")
    with pytest.raises(ballcover.ReadError, match=r"bad.obj: line 3: bad number `zero`") as e:
        ballcover.load(bad)
    assert e.value.line == 3 and e.value.source == str(bad)
    with pytest.raises(ballcover.ReadError, match="cannot tell the mesh format"):
        ballcover.load(tmp_path / "mesh.xyz")
    with pytest.raises(ballcover.SettingsError, match="unknown mesh format"):
        ballcover.load(bad, format="dxf")


@pytest.mark.parametrize(
    "options,message",
    [
        ({"offset": "-1%"}, "offset `-1%` must be a positive number"),
        ({"offset": 0}, "must be a positive number"),
        ({"offset": float("nan")}, "must be a positive number"),
        ({"offset": True}, "offset: expected a number"),
        ({"count": 0}, "must be a positive whole number"),
        ({"count": 2.5}, "count: expected a whole number"),
        ({"cover": "volume"}, "unknown cover target `volume`"),
        ({"inside": "maybe"}, "unknown inside method `maybe`"),
        ({"engine": "fast"}, "expected `rust` or `highs`"),
        ({"engine": "highs"}, "no HiGHS"),
        ({"highs_time_limit": 5}, "needs HiGHS"),
        ({"time_limit": -1}, "must be a positive number of seconds"),
        ({"scale": 0}, "the scale must be a finite number > 0"),
    ],
)
def test_bad_options_raise_settings_error(tet, options, message):
    with pytest.raises(ballcover.SettingsError, match=message) as e:
        ballcover.cover(*tet, **options)
    assert isinstance(e.value, ValueError)


def test_offset_above_the_box_warns(tet):
    with pytest.warns(ballcover.BallcoverWarning, match="above 100%"):
        ballcover.cover(*tet, offset="150%", metrics=False)


def test_bad_balls_for_verify(tet):
    with pytest.raises(ballcover.BallsError, match=r"centers: expected shape \(n, 3\)"):
        ballcover.verify(*tet, np.zeros((2, 2)), np.ones(2))
    with pytest.raises(ballcover.BallsError, match=r"radii: expected shape \(2,\)"):
        ballcover.verify(*tet, np.zeros((2, 3)), np.ones(3))


def test_robot_errors(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="r">\n  <link name="a">\n</robot>\n')
    with pytest.raises(ballcover.RobotError, match=r"bad.urdf:3:\d+: malformed XML"):
        ballcover.robot(bad)
    with pytest.raises(ballcover.ReadError, match="cannot read"):
        ballcover.robot(tmp_path / "missing.urdf")
    with pytest.raises(ballcover.SettingsError, match="geometry `inertial`"):
        ballcover.robot(bad, geometry="inertial")


def test_memory_limit_refuses_up_front_and_names_what_fits():
    v, f = ballcover.load(mesh_path("organic/bunny_closed_3485v.off"))
    with pytest.raises(ballcover.MemoryLimitError, match="memory") as e:
        ballcover.cover(v, f, offset="3%", memory_limit="1M", metrics=False)
    assert isinstance(e.value, MemoryError)
    with pytest.raises(ballcover.SettingsError):
        ballcover.cover(v, f, memory_limit="lots")
    # "off" and a generous limit run as without one.
    a = ballcover.cover(v, f, offset="3%", memory_limit="off", metrics=False)
    b = ballcover.cover(v, f, offset="3%", memory_limit="20G", metrics=False)
    assert np.array_equal(a.radii, b.radii) and len(a) > 0
