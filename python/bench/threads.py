"""Two Python threads against two calls in a row, on the bunny (3,485
vertices) at the default offset: what the released GIL buys.

Prints one table: per setting (``threads=1``, one core per call; the shared
pool, which one call already keeps busy) the best of ``--rounds`` times for
two calls in a row and for two calls on two threads, their ratio, and the
same for a reference job known to run in parallel when two cores are free
(SHA-256 of a 48 MiB buffer; hashlib releases the GIL over large buffers).
On a shared machine compare the ratio with the reference's, not with 0.5.

    python python/bench/threads.py [MESH] [--rounds 3]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import threading
import time
from pathlib import Path

import ballcover

REPO = Path(__file__).resolve().parents[2]


def best_pair(run, rounds):
    run()
    seq = thr = float("inf")
    for _ in range(rounds):
        t = time.perf_counter()
        run()
        run()
        seq = min(seq, time.perf_counter() - t)
        ts = [threading.Thread(target=run) for _ in range(2)]
        t = time.perf_counter()
        for th in ts:
            th.start()
        for th in ts:
            th.join()
        thr = min(thr, time.perf_counter() - t)
    return seq, thr


def main() -> int:
    data = Path(os.environ.get("BALLCOVER_DATA", REPO / ".." / "shared" / "data" / "meshes"))
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("mesh", nargs="?", default=str(data / "organic" / "bunny_closed_3485v.off"))
    p.add_argument("--rounds", type=int, default=3)
    a = p.parse_args()
    v, f = ballcover.load(a.mesh)
    buf = b"x" * (48 << 20)
    jobs = [
        ("ballcover threads=1", lambda: ballcover.cover(v, f, metrics=False, threads=1)),
        ("ballcover shared pool", lambda: ballcover.cover(v, f, metrics=False)),
        ("sha256 (reference)", lambda: hashlib.sha256(buf).digest()),
    ]
    print(f"{os.cpu_count()} cores; best of {a.rounds}")
    print(f"| job | two in a row s | two threads s | threads / in a row |")
    print("|---|---|---|---|")
    for name, run in jobs:
        seq, thr = best_pair(run, a.rounds)
        print(f"| {name} | {seq:.3f} | {thr:.3f} | {thr / seq:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
