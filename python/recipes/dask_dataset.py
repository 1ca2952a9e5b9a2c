"""Recipe: spherize a dataset of meshes on a Dask cluster.

One task per mesh (``dask.bag`` over the file paths, one partition each),
gathered into one table: a row per mesh with its points, balls, proven lower
bound, pure greedy count, offset, quality figures, time and worker. A mesh
that ballcover refuses becomes a row with its error, so one broken file does
not sink the dataset. ``ballcover.cover`` releases the GIL, so a worker with
several threads covers several meshes at once; the library also uses every
core of its machine for one mesh, so one thread per worker is the default.

Run it on your own files (a local cluster of two worker processes, or an
existing scheduler with ``--scheduler tcp://host:8786``)::

    python recipes/dask_dataset.py meshes/*.obj --offset 1% --workers 2

or from Python::

    from distributed import Client, LocalCluster
    from dask_dataset import cover_dataset, format_table
    with LocalCluster(n_workers=2, threads_per_worker=1) as c, Client(c) as client:
        rows = cover_dataset(paths, client, offset="1%")   # or count=100, cover="surface"
    print(format_table(rows))          # or pandas.DataFrame(rows)

Every worker needs ``ballcover`` installed (``pip install ./python``); this
file need not be there: the task function is the package's
(``ballcover.dataset_row``: one mesh file to one row, its error caught).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Dict, Iterable, List

import ballcover

COLUMNS = ["points", "balls", "lower_bound", "greedy", "optimal", "offset_percent",
           "surface_coverage", "max_protrusion", "seconds"]


def cover_dataset(paths: Iterable[str], client: Any, **options: Any) -> List[Dict[str, Any]]:
    """Covers every mesh in ``paths`` on the cluster behind ``client``, one
    task per mesh, with :func:`ballcover.cover`'s ``options``; returns the
    rows in the order of ``paths``."""
    import dask.bag as db

    paths = [str(p) for p in paths]
    if not paths:
        return []
    # The task function is the package's, so every worker can import it.
    bag = db.from_sequence(paths, npartitions=len(paths)).map(ballcover.dataset_row, **options)
    return client.compute(bag, sync=True)


def format_table(rows: List[Dict[str, Any]]) -> str:
    """The rows as a fixed-width text table, with a total line."""

    def cell(v: Any) -> str:
        if v is None:
            return "-"
        if isinstance(v, bool):
            return "yes" if v else "no"
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    head = ["mesh", *COLUMNS, "worker", "error"]
    body = [[os.path.basename(r["mesh"]), *(cell(r[c]) for c in COLUMNS), r["worker"],
             r["error"] or ""] for r in rows]
    balls = sum(r["balls"] or 0 for r in rows)
    wall = sum(r["wall_seconds"] for r in rows)
    body.append([f"total ({len(rows)} meshes)", "", str(balls)] + [""] * (len(COLUMNS) - 3)
                + [f"{wall:.4g}", "", ""])
    widths = [max(len(str(x)) for x in col) for col in zip(head, *body)]
    lines = ["  ".join(str(x).ljust(w) for x, w in zip(line, widths)).rstrip()
             for line in [head, *body]]
    return "\n".join(lines)


def main(argv: List[str]) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("meshes", nargs="+")
    p.add_argument("--offset", default=None, help="as ballcover approx --offset (default 1%%)")
    p.add_argument("--count", type=int, default=None, help="as ballcover approx --count")
    p.add_argument("--cover", default="vertices", help="vertices or surface")
    p.add_argument("--workers", type=int, default=2, help="local worker processes")
    p.add_argument("--scheduler", default=None, help="address of an existing scheduler")
    a = p.parse_args(argv)
    from distributed import Client, LocalCluster

    options = {"offset": a.offset, "count": a.count, "cover": a.cover}
    if a.scheduler:
        with Client(a.scheduler) as client:
            rows = cover_dataset(a.meshes, client, **options)
    else:
        with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            rows = cover_dataset(a.meshes, client, **options)
    print(format_table(rows))
    return 1 if any(r["error"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
