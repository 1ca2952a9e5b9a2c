"""Ball files from Python: the CLI's writers and readers, whole or not at
all, and the CLI reads back what Python wrote."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import ballcover
from conftest import mesh_path

MESH = "organic/bunny_closed_1839v.obj"


@pytest.fixture(scope="module")
def result():
    v, f = ballcover.load(mesh_path(MESH))
    return ballcover.cover(v, f, offset="2%")


@pytest.mark.parametrize("fmt", ["json", "sph", "txt", "csv", "yaml", "urdf"])
def test_saved_balls_read_back(result, tmp_path, fmt):
    path = tmp_path / f"balls.{fmt}"
    result.save(path)
    c, r = ballcover.read_balls(path)
    assert c.shape == result.centers.shape and r.shape == result.radii.shape
    if fmt == "json":
        # JSON keeps every bit.
        assert np.array_equal(c, result.centers) and np.array_equal(r, result.radii)
    else:
        assert np.allclose(c, result.centers, rtol=1e-9, atol=1e-12)
        assert np.allclose(r, result.radii, rtol=1e-9, atol=1e-12)


def test_python_writes_the_clis_bytes(cli, result, tmp_path):
    for fmt in ["sph", "yaml", "csv"]:
        ours = tmp_path / f"py.{fmt}"
        theirs = tmp_path / f"cli.{fmt}"
        run = subprocess.run(
            [str(cli), "--quiet", "approx", str(mesh_path(MESH)), "--offset", "2%", "-o", str(theirs)],
            capture_output=True, text=True,
        )
        assert run.returncode == 0, run.stderr
        result.save(ours)
        assert ours.read_bytes() == theirs.read_bytes(), fmt


def test_the_cli_verifies_a_json_file_saved_from_python(cli, result, tmp_path):
    path = tmp_path / "balls.json"
    result.save(path)
    run = subprocess.run(
        [str(cli), "--quiet", "verify", str(mesh_path(MESH)), str(path)],
        capture_output=True, text=True,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    import json

    written = json.loads(path.read_text())
    assert written["report"]["ball_count"] == len(result)


@pytest.mark.parametrize("fmt", ["ply", "obj", "gltf", "glb"])
def test_mesh_formats_are_written(result, tmp_path, fmt):
    path = tmp_path / f"balls.{fmt}"
    ballcover.save(path, result.centers, result.radii, subdivisions=0)
    assert path.stat().st_size > 20 * len(result)


def test_bad_saves_raise_and_leave_the_old_file(result, tmp_path):
    path = tmp_path / "balls.sph"
    path.write_text("old\n")
    with pytest.raises(ballcover.SettingsError, match="unknown output format"):
        ballcover.save(path, result.centers, result.radii, format="stl")
    radii = result.radii.copy()
    radii[3] = np.nan
    with pytest.raises(ballcover.BallsError, match="ball 3"):
        ballcover.save(path, result.centers, radii)
    with pytest.raises(ballcover.BallsError):
        ballcover.save(path, result.centers, result.radii[:-1])
    assert path.read_text() == "old\n"
    with pytest.raises(ballcover.WriteError, match="does not exist"):
        ballcover.save(tmp_path / "no" / "balls.sph", result.centers, result.radii)
    with pytest.raises(ballcover.SettingsError, match="cannot tell the output format"):
        ballcover.save(tmp_path / "balls", result.centers, result.radii)
    with pytest.raises(ballcover.SettingsError, match="subdivisions"):
        ballcover.save(path, result.centers, result.radii, subdivisions=-1)


def test_reading_a_bad_ball_file_names_it(tmp_path):
    with pytest.raises(ballcover.ReadError):
        ballcover.read_balls(tmp_path / "missing.json")
    bad = tmp_path / "bad.sph"
    bad.write_text("1 2\n0 0 0 x\n")
    with pytest.raises(ballcover.ReadError, match="bad.sph"):
        ballcover.read_balls(bad)
