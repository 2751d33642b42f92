"""Benchmark: the vortex kernel's bounded calls (Ctrl-C within one call) against one call.

``grouped_segment_velocity`` splits its work into compiled calls of at most
``vortex._CALL_PAIRS`` point-segment pairs, so that a signal is handled between them.
The baseline in the same run is the same function with the bound lifted (one call, as before).
Prints the best wall time of ``--repeat`` alternating runs of each, their ratio, and whether the
velocities are bit-identical.  No assertion: the figures are printed, not tested.

Run:  PYTHONPATH=src python benchmarks/bench_vortex_calls.py [--repeat 4] [--points 20000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from activerotor.inflow import vortex


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=4)
    ap.add_argument("--points", type=int, default=20000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    p = s = args.points
    pts = rng.normal(size=(p, 3))
    a = rng.normal(size=(s, 3))
    b = a + 0.1 * rng.normal(size=(s, 3))
    g, c = rng.normal(size=s), np.full(s, 0.02)
    po, so = [0, 2 * p // 5, p], [0, 9 * s // 20, s]
    pairs = (po[1] * so[1]) + (p - po[1]) * (s - so[1])
    vortex.grouped_segment_velocity(pts[:8], [0, 8], a[:8], b[:8], g[:8], c[:8], [0, 8])
    bound = vortex._CALL_PAIRS
    best = {"bounded": float("inf"), "one call": float("inf")}
    out = {}
    for _ in range(args.repeat):
        for name, limit in (("one call", 1 << 62), ("bounded", bound)):
            vortex._CALL_PAIRS = limit
            t0 = time.perf_counter()
            out[name] = vortex.grouped_segment_velocity(pts, po, a, b, g, c, so)
            best[name] = min(best[name], time.perf_counter() - t0)
    vortex._CALL_PAIRS = bound
    print(f"{pairs:.3g} pairs, {vortex._threads()} numba threads, bound {bound} pairs a call")
    for name, t in best.items():
        print(f"  {name:9s} {t:7.3f} s  {pairs / t / 1e6:8.1f} Mpairs/s")
    print(f"  ratio bounded/one call {best['bounded'] / best['one call']:.3f}; bit-identical: "
          f"{np.array_equal(out['bounded'], out['one call'])}")


if __name__ == "__main__":
    main()
