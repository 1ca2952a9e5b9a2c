"""The GIL is released while ballcover computes: Python code runs beside a
call. The test times nothing: the GIL's rules make the held and the released
cases differ in kind, not in degree, so load on the machine cannot flip it.
The speed of two threads against two calls in a row is a benchmark
(``python/bench/threads.py``)."""

from __future__ import annotations

import threading
import time

import pytest

import ballcover
from conftest import mesh_path

SMALL = "organic/bunny_closed_3485v.off"
LARGE = "organic/dragon_closed_50000v.obj"


def calls():
    """Each heavy entry point, as a call on arrays read once."""
    v, f = ballcover.load(mesh_path(SMALL))
    dv, df = ballcover.load(mesh_path(LARGE))
    r = ballcover.cover(dv, df, offset="1%", metrics=False)
    return {
        "cover": lambda: ballcover.cover(v, f, metrics=False),
        "check": lambda: ballcover.check(dv, df, self_intersections=True),
        "verify": lambda: ballcover.verify(dv, df, r.centers, r.radii),
    }


CALLS = calls()


@pytest.mark.parametrize("name", sorted(CALLS))
def test_python_runs_while_a_call_computes(name):
    """The main thread stamps the clock in a loop while another thread makes
    the call. Were the GIL held through the call, no stamp could fall inside
    it but for one switch interval (5 ms) at its start: a thread that holds
    the GIL in native code never yields it, and the stamping loop cannot
    run without it. Released, the loop runs all through the call. So the
    middle half of the call must hold stamps."""
    run = CALLS[name]
    run()  # warm up
    spans = []

    def work():
        t0 = time.perf_counter()
        run()
        spans.append((t0, time.perf_counter()))

    worker = threading.Thread(target=work)
    stamps = []
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    ((t0, t1),) = spans
    lo, hi = t0 + 0.25 * (t1 - t0), t1 - 0.25 * (t1 - t0)
    inside = sum(lo <= s <= hi for s in stamps)
    print(f"\n{name}: call {(t1 - t0) * 1e3:.0f} ms; {len(stamps)} stamps, {inside} in its middle half")
    assert t1 - t0 > 0.1, f"the call took {t1 - t0:.3f} s: too short to tell"
    assert inside > 0, f"the main thread did not run during the {name} call: the GIL was held"
