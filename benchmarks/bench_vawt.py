"""Benchmark: a 30-point Cp(x) curve of the Sandia 5-m by the double-multiple streamtube
model at 10 slices x 36 azimuthal intervals (18 streamtubes, 36 discs per slice), static
and with Gormont-Berg dynamic stall. Prints the wall time (best of --repeats) and the
disc-solves per second (each disc is one root find of its momentum balance).

    python3 benchmarks/bench_vawt.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bem_sheet.inputs.vawt_case import load_dmst_case
from bem_sheet.vawt.dmst import dmst


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    rot = load_dmst_case("sandia_5m").with_values(slices=10, streamtubes=36)
    x = np.linspace(1.5, 9.0, 30)
    dmst(rot, x[:3])  # warm-up
    discs = x.size * rot.slices * rot.streamtubes
    for ds in ("none", "gormont-berg"):
        r = rot.with_values(dynamic_stall=ds)
        best = np.inf
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            res = dmst(r, x)
            best = min(best, time.perf_counter() - t0)
        solves = discs * res.passes
        print(f"DMST {ds:13s}: {x.size} points x {rot.slices} slices x {rot.streamtubes} discs "
              f"({res.passes} pass{'es' if res.passes > 1 else ''}) in {best:.3f} s = "
              f"{solves / best:,.0f} disc-solves/s; Cp max {res.curve.cp.max():.4f}")


if __name__ == "__main__":
    main()
