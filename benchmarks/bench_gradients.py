"""Benchmark: the full gradient of a 1000-point TSR sweep of the flat NREL 5MW (nrel5mw_flat),
against bem_sheet's own sweep without derivatives and CCBlade's with derivatives=True, side by
side in one run (issue 25: goals <= 3x and >= 50x faster).

bem_sheet: ``sweep(case, tsr=..., derivatives=True)`` (every output's derivative in every
variable: chord, twist and radius at each of the 17 stations and the nine scalars) against
``sweep(case, tsr=...)``, interleaved, best of ``--repeats``; also the same gradient with the
element chain on dual numbers (``gradients.USE_FAST_CHAIN = False``, the path every case
not covered by hawt/fastchain.py takes), and the largest difference between the two.
CCBlade: its ``evaluate`` with ``derivatives=True`` on the same blade, polars (linear lookup,
the slope as derivative) and points, in the wisdem venv (``--ccblade-python``, default
/work/venv-ccb/bin/python) through benchmarks/make_ccblade_gradients.py; ``--ccblade-points``
of the points (all by default), its time scaled per point when fewer.

    PYTHONPATH=$PWD python benchmarks/bench_gradients.py [--points 1000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_solver import export  # noqa: E402

import bem_sheet  # noqa: E402
from bem_sheet.hawt import gradients  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--ccblade-points", type=int, default=None)
    ap.add_argument("--ccblade-repeats", type=int, default=1)
    ap.add_argument("--ccblade-python", default="/work/venv-ccb/bin/python")
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        case = bem_sheet.load_case("nrel5mw_flat")
    tsr = np.linspace(3.0, 14.0, args.points)
    bem_sheet.sweep(case, tsr=tsr[:10], derivatives=True)  # warm-up
    plain, grad, cpu_plain, cpu_grad, ratios = np.inf, np.inf, np.inf, np.inf, []
    cpu_dual = np.inf
    for _ in range(args.repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        df0 = bem_sheet.sweep(case, tsr=tsr)
        t1, c1 = time.perf_counter(), time.process_time()
        df1 = bem_sheet.sweep(case, tsr=tsr, derivatives=True)
        t2, c2 = time.perf_counter(), time.process_time()
        plain, grad = min(plain, t1 - t0), min(grad, t2 - t1)
        cpu_plain, cpu_grad = min(cpu_plain, c1 - c0), min(cpu_grad, c2 - c1)
        ratios.append((c2 - c1) / (c1 - c0))
        gradients.USE_FAST_CHAIN = False
        try:
            c3 = time.process_time()
            df2 = bem_sheet.sweep(case, tsr=tsr, derivatives=True)
            cpu_dual = min(cpu_dual, time.process_time() - c3)
        finally:
            gradients.USE_FAST_CHAIN = True
    g = df1.attrs["gradients"]
    n_deriv = sum(np.asarray(a).size for per in g.values() for a in per.values())
    print(f"bem_sheet sweep, {tsr.size} points: {plain:.4f} s; with the full gradient "
          f"({n_deriv:,} derivatives): {grad:.4f} s = {grad / plain:.2f}x the plain sweep "
          f"(goal <= 3x); power equal: {bool(np.array_equal(df0.power_W, df1.power_W))}")
    print(f"  in CPU time (less sensitive to other processes): {cpu_plain:.4f} s and "
          f"{cpu_grad:.4f} s = {cpu_grad / cpu_plain:.2f}x; median of the {args.repeats} "
          f"interleaved pairs {np.median(ratios):.2f}x")
    g2 = df2.attrs["gradients"]
    diff = max(float(np.max(np.abs(g[o][v] - g2[o][v])) / max(np.max(np.abs(g2[o][v])), 1e-300))
               for o in g for v in g[o])
    print(f"  the element chain on dual numbers instead (USE_FAST_CHAIN = False): "
          f"{cpu_dual:.4f} s CPU = {cpu_dual / cpu_plain:.2f}x; the two gradients differ by "
          f"at most {diff:.1e} of each array's largest value "
          f"(tests/test_gradient_speed_paths.py)")
    exe = Path(args.ccblade_python)
    if not exe.exists():
        print(f"CCBlade: skipped, no wisdem venv at {exe}")
        return
    n_cc = min(args.ccblade_points or tsr.size, tsr.size)
    sub = tsr[np.linspace(0, tsr.size - 1, n_cc).round().astype(int)]
    V = np.full(sub.size, case.operating.wind_speed_m_s)
    rpm = sub * V / case.rotor.tip_radius_m * 30.0 / np.pi
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(export(case, V, rpm, np.zeros(sub.size)), fh)
    proc = subprocess.run([str(exe), str(HERE / "make_ccblade_gradients.py"), "--ccblade", fh.name,
                           "--time", str(args.ccblade_repeats)], capture_output=True, text=True)
    Path(fh.name).unlink()
    if proc.returncode != 0:
        print("CCBlade failed:", proc.stderr[-2000:], file=sys.stderr)
        sys.exit(1)
    cc = json.loads(proc.stdout.strip().splitlines()[-1])["seconds"] * tsr.size / sub.size
    note = "" if sub.size == tsr.size else f" (measured on {sub.size} points, scaled)"
    print(f"CCBlade evaluate with derivatives=True, {tsr.size} points: {cc:.3f} s{note}")
    print(f"ratio CCBlade / bem_sheet with gradients: {cc / grad:.0f}x (goal >= 50x)")


if __name__ == "__main__":
    main()
