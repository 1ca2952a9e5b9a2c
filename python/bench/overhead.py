"""The Python call's overhead over the library call, on the bunny at 1%.

Times ``ballcover.cover(vertices, faces, offset="1%")`` on arrays read
once, against the same library call made from Rust
(``examples/approx_time.rs``: ``ValidMesh::new`` + ``pipeline::approx`` on
the mesh read once), in alternating rounds so that both see the same load
on a shared machine; the best time of each side is compared (the least
disturbed run). The Python side includes everything the package adds:
array conversion, welding and cleaning the arrays as a file is, the GIL
release, the report's JSON and the result arrays. Goal: at most 5%.

    cargo build --release --example approx_time
    python python/bench/overhead.py [MESH] [--rounds 4] [--runs 2]

MESH defaults to the shared full-resolution bunny
(``$BALLCOVER_DATA/organic/bunny_closed_34834v.obj``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import time
from pathlib import Path

import ballcover

REPO = Path(__file__).resolve().parents[2]


def main() -> int:
    data = Path(os.environ.get("BALLCOVER_DATA", REPO / ".." / "shared" / "data" / "meshes"))
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mesh", nargs="?", default=str(data / "organic" / "bunny_closed_34834v.obj"))
    p.add_argument("--offset", default="1%")
    p.add_argument("--rounds", type=int, default=4)
    p.add_argument("--runs", type=int, default=2, help="runs per side and round")
    p.add_argument("--timer", default=str(REPO / "target" / "release" / "examples" / "approx_time"))
    a = p.parse_args()
    if not Path(a.timer).is_file():
        raise SystemExit(f"{a.timer} is missing: cargo build --release --example approx_time")
    v, f = ballcover.load(a.mesh)
    rust, py = [], []
    balls = None
    for _ in range(a.rounds):
        out = subprocess.run([a.timer, a.mesh, a.offset, str(a.runs)], check=True,
                             capture_output=True, text=True).stdout
        r = json.loads(out)
        rust += r["seconds"]
        for _ in range(a.runs):
            t = time.perf_counter()
            c = ballcover.cover(v, f, offset=a.offset)
            py.append(time.perf_counter() - t)
        assert len(c) == r["balls"], (len(c), r["balls"])
        balls = len(c)
    rows = [("library (Rust)", rust), ("ballcover.cover (Python)", py)]
    print(f"{Path(a.mesh).name} at {a.offset}: {len(v)} vertices, {balls} balls; "
          f"{a.rounds} rounds x {a.runs} runs per side")
    print(f"{'':26} {'best s':>8} {'median s':>9}")
    for name, t in rows:
        print(f"{name:26} {min(t):8.3f} {statistics.median(t):9.3f}")
    best = min(py) / min(rust) - 1
    med = statistics.median(py) / statistics.median(rust) - 1
    print(f"{'overhead':26} {100 * best:7.1f}% {100 * med:8.1f}%   (goal: at most 5%)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
