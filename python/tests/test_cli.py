"""The Python call gives the CLI's balls, in the CLI's order, and the CLI's
report (the same fields and values, less the times)."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

import ballcover
from conftest import mesh_path


def without_times(x):
    """The report with every timing and the memory estimate removed (they
    differ run to run: the time taken, the memory the process held)."""
    if isinstance(x, dict):
        return {k: without_times(v) for k, v in x.items() if k not in ("timings_ms", "memory")}
    if isinstance(x, list):
        return [without_times(v) for v in x]
    return x


CASES = [
    ("organic/bunny_closed_1839v.obj", ["--offset", "1%"], {"offset": "1%"}),
    ("organic/bunny_closed_1839v.obj", ["--offset", "0.004"], {"offset": 0.004}),
    ("organic/bunny_closed_1839v.obj", ["--count", "60"], {"count": 60}),
    ("genus/torus_576v.ply", ["--cover", "surface", "--offset", "3%"], {"cover": "surface", "offset": "3%"}),
    # On the winding path (five overlapping hulls).
    ("multibody/duck_vhacd_5hulls.obj", [], {}),
    ("cad/angle_block_g1.stl", ["--scale", "0.001"], {"scale": 0.001}),
]


@pytest.mark.parametrize("relative,flags,options", CASES, ids=[" ".join([c[0]] + c[1]) for c in CASES])
def test_same_balls_and_report_as_the_cli(cli, tmp_path, relative, flags, options):
    path = mesh_path(relative)
    out = tmp_path / "balls.json"
    run = subprocess.run(
        [str(cli), "--quiet", "approx", str(path), *flags, "-o", str(out)],
        capture_output=True, text=True,
    )
    assert run.returncode == 0, run.stderr
    written = json.loads(out.read_text())
    scale = options.pop("scale", 1.0)
    v, f = ballcover.load(path, scale)
    r = ballcover.cover(v, f, **options)
    expected_c = np.array([b["center"] for b in written["balls"]])
    expected_r = np.array([b["radius"] for b in written["balls"]])
    # Bit for bit, in the same order.
    assert r.centers.shape == expected_c.shape
    assert np.array_equal(r.centers, expected_c)
    assert np.array_equal(r.radii, expected_r)
    report = dict(written["report"])
    if written.get("count_search") is not None:
        report["count_search"] = written["count_search"]
    assert without_times(r.report) == without_times(report)
    assert r.lower_bound == report["lower_bound"] and r.greedy == report["greedy_balls"]


def test_check_report_is_the_clis(cli):
    path = mesh_path("broken/cow_nonmanifold_edge.off")
    run = subprocess.run([str(cli), "check", str(path), "--json"], capture_output=True, text=True)
    cli_report = json.loads(run.stdout)
    v, f = ballcover.load(path)
    mine = ballcover.check(v, f)
    # The arrays hold the welded mesh, so record counts and the source name
    # differ from the file's; the verdict, defects' kinds and measures agree.
    for key in ("accepted", "closed", "manifold", "shells", "inside_method", "vertices", "triangles"):
        assert mine[key] == cli_report[key], key
    assert [d["kind"] for d in mine["defects"]] == [d["kind"] for d in cli_report["defects"]]
    assert mine["volume"] == pytest.approx(cli_report["volume"], rel=1e-12)
