"""The GIL is released while ballcover computes: Python code runs beside a
call, and two threads cover two meshes faster than two calls in a row."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import ballcover
from conftest import mesh_path

MESH = "organic/bunny_closed_3485v.off"


def test_python_runs_while_a_cover_computes():
    """The main thread keeps running Python code during a call made in
    another thread: its longest pause is a small part of the call (were the
    GIL held, it would be the whole call)."""
    v, f = ballcover.load(mesh_path(MESH))
    ballcover.cover(v, f, metrics=False)  # warm up
    done = threading.Event()
    spans = []

    def work():
        t = time.perf_counter()
        ballcover.cover(v, f, metrics=False)
        spans.append(time.perf_counter() - t)
        done.set()

    worker = threading.Thread(target=work)
    ticks = 0
    longest = 0.0
    worker.start()
    last = time.perf_counter()
    while not done.is_set():
        ticks += 1
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
    worker.join()
    call = spans[0]
    print(f"\ncall {call * 1e3:.0f} ms; main thread: {ticks} iterations, longest pause {longest * 1e3:.1f} ms")
    assert ticks > 1000
    assert longest < 0.5 * call, f"the main thread stalled {longest:.3f} s of a {call:.3f} s call"


TIMING = r"""
import hashlib, sys, threading, time
import ballcover
v, f = ballcover.load(sys.argv[1])
threads = None if sys.argv[2] == "pool" else int(sys.argv[2])
data = b"x" * (48 << 20)
jobs = {
    "ballcover": lambda: ballcover.cover(v, f, metrics=False, threads=threads),
    # A reference that certainly runs in parallel when two cores are free
    # (hashlib releases the GIL over large buffers).
    "sha256": lambda: hashlib.sha256(data).digest(),
}
for name, run in jobs.items():
    run()
    best_seq = best_thr = float("inf")
    for _ in range(3):
        t = time.perf_counter(); run(); run(); best_seq = min(best_seq, time.perf_counter() - t)
        ts = [threading.Thread(target=run) for _ in range(2)]
        t = time.perf_counter()
        for th in ts: th.start()
        for th in ts: th.join()
        best_thr = min(best_thr, time.perf_counter() - t)
    print(name, best_seq, best_thr)
"""


def timing(threads: str):
    out = subprocess.run(
        [sys.executable, "-c", TIMING, str(mesh_path(MESH)), threads],
        capture_output=True, text=True, check=True,
    ).stdout.split("\n")
    return {l.split()[0]: (float(l.split()[1]), float(l.split()[2])) for l in out if l.strip()}


def test_two_threads_beat_two_sequential_calls():
    """Each call on a thread of its own (``threads=1``): two Python threads
    take less than two calls in a row when two cores are free, which only a
    released GIL allows. The machine is shared, so the ratio is compared
    with that of a reference job known to run in parallel (SHA-256 of a
    large buffer) measured alongside: it must not be clearly worse. Best of
    three; the figures are printed, with the default (the shared pool, which
    one call already keeps busy)."""
    assert (os.cpu_count() or 1) >= 2
    t = timing("1")
    (seq, thr), (rseq, rthr) = t["ballcover"], t["sha256"]
    print(f"\nthreads=1: two sequential calls {seq:.3f} s, two threads {thr:.3f} s: "
          f"{thr / seq:.2f} of sequential (reference job: {rthr / rseq:.2f})")
    pseq, pthr = timing("pool")["ballcover"]
    print(f"shared pool: two sequential calls {pseq:.3f} s, two threads {pthr:.3f} s: "
          f"{pthr / pseq:.2f} of sequential")
    assert thr / seq < rthr / rseq + 0.15, (
        f"two threads took {thr / seq:.2f} of two sequential calls; the reference job "
        f"{rthr / rseq:.2f}"
    )
