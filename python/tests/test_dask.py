"""The dataset recipe (recipes/dask_dataset.py) on a local Dask cluster of
two worker processes over a handful of shared meshes: one task per mesh,
one table, the same balls as a direct call."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path


import ballcover
from conftest import mesh_path

RECIPE = Path(__file__).resolve().parents[1] / "recipes" / "dask_dataset.py"
MESHES = [
    "organic/bunny_closed_1839v.obj",
    "organic/decimated_knight_502v.off",
    "genus/torus_576v.ply",
    "thin/bone_1513v.ply",
    "cad/angle_block_g1.stl",
    "multibody/duck_vhacd_5hulls.obj",
]


def load_recipe():
    """The recipe as a user's own module, which the workers cannot import."""
    spec = importlib.util.spec_from_file_location("dask_dataset", RECIPE)
    module = importlib.util.module_from_spec(spec)
    sys.modules["dask_dataset"] = module
    spec.loader.exec_module(module)
    return module


def test_recipe_on_two_workers():
    # A declared test dependency (CI installs it): missing, the test fails.
    from distributed import Client, LocalCluster

    recipe = load_recipe()
    paths = [str(mesh_path(m)) for m in MESHES]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        rows = recipe.cover_dataset(paths, client, offset="1%")
    workers = {r["worker"] for r in rows}
    print("\n" + recipe.format_table(rows))
    assert [r["mesh"] for r in rows] == paths
    assert len(workers) == 2, f"the tasks ran on {workers}"
    for r in rows:
        direct = ballcover.cover_file(r["mesh"], offset="1%")
        assert r["balls"] == len(direct) and r["lower_bound"] == direct.lower_bound
        assert 1 <= r["lower_bound"] <= r["balls"] < r["points"]
        assert r["error"] is None


def test_recipe_reports_a_bad_mesh_as_a_row(tmp_path):
    """One broken file does not sink the dataset: its row says why."""
    empty = mesh_path("broken/empty.obj")
    row = ballcover.dataset_row(str(empty), offset="1%")
    assert row["balls"] is None and "MeshError" in row["error"] and "no faces" in row["error"]
    assert "no faces" in load_recipe().format_table([row])
