"""Benchmark: what the exact gradients buy the blade optimiser (issue 25 item 3).

On the NREL 5-MW (bundled ``nrel5mw``: precone, tilt, 4 sectors, its controller; AEP at a
Rayleigh mean wind of 7.5 m/s, chord and twist at 8 control points: 16 design variables)
it times, interleaved round by round so that the machine's load falls on all alike:

    exact   one power curve with derivatives=True and aep(...).gradients: the AEP, the
            thrusts and their gradients, as optimize_blade evaluates one point
    fd      the same gradients by central differences of the AEP and thrusts over the 16
            control values (32 power curves), what an optimiser without them would pay

and prints the medians (CPU time of this process), their ratio, and the largest relative
difference between the two gradients (the central differences' own error, step 1e-4 of
each scaled variable). Then, once, the full optimisation from the baseline blade as the
report runs it: iterations, evaluations, CPU time.

    PYTHONPATH=$PWD python3 benchmarks/bench_optimize.py [--repeats 5] [--no-full]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from bem_sheet.hawt.control import power_curve
from bem_sheet.hawt.energy import aep
from bem_sheet.hawt.optimize import optimize_blade
from bem_sheet.hawt.optimize_problem import build_blade_problem as _problem
from bem_sheet.inputs.case import load_case

#: Central-difference step in the scaled design variables (chord / 4.652 m, twist / 10 deg).
FD_STEP = 1e-4


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--no-full", action="store_true", help="skip the full optimisation")
    args = ap.parse_args()
    case = load_case("nrel5mw")
    kw = dict(mean_wind_m_s=7.5, max_chord_m=4.652, thrust_ratio=1.0, max_tip_speed_m_s=80.0,
              control_points=8, max_chord_radius_m=15.85)
    prob, _ = _problem(case, "aep", 7.5, None, 4.652, None, None, 1.0, 80.0, 8, False, 15.85,
                       None, None, 100, 1e-10)
    cc, *_ = np.linalg.lstsq(prob.M, case.blade.chord_m, rcond=None)
    tc, *_ = np.linalg.lstsq(prob.M, case.blade.twist_deg, rcond=None)
    x0 = prob.join(cc, tc, prob.tsr0)

    def exact() -> tuple[np.ndarray, np.ndarray]:
        prob.cache.clear()
        return prob.jac(x0), prob.thrust_jac(x0)

    def plain(x: np.ndarray) -> tuple[float, np.ndarray]:
        """The scaled objective and thrust constraints from a power curve without
        derivatives (what a finite-difference optimiser evaluates)."""
        curve = power_curve(prob.case_at(x))
        run = ~curve.parked.to_numpy(dtype=bool)
        value = aep(curve, mean_wind_m_s=7.5).aep_MWh
        return -value / prob.reference, 1.0 - curve.thrust_N.to_numpy()[run] / prob.thrust_limit

    def fd() -> tuple[np.ndarray, np.ndarray]:
        g = np.empty(x0.size)
        J = None
        for i in range(x0.size):
            e = np.zeros(x0.size)
            e[i] = FD_STEP
            f1, t1 = plain(x0 + e)
            f0, t0 = plain(x0 - e)
            g[i] = (f1 - f0) / (2 * FD_STEP)
            col = (t1 - t0) / (2 * FD_STEP)
            J = np.empty((col.size, x0.size)) if J is None else J
            J[:, i] = col
        return g, J

    times: dict[str, list[float]] = {"exact": [], "fd": []}
    results = {}
    for _ in range(args.repeats):
        for name, fn in (("exact", exact), ("fd", fd)):
            t = time.process_time()
            results[name] = fn()
            times[name].append(time.process_time() - t)
    med = {k: statistics.median(v) for k, v in times.items()}
    (ge, Je), (gf, Jf) = results["exact"], results["fd"]
    dg = float(np.max(np.abs(ge - gf)) / np.max(np.abs(ge)))
    dJ = float(np.max(np.abs(Je - Jf)) / np.max(np.abs(Je)))
    print(f"one evaluation with its gradient (16 variables), CPU medians of {args.repeats}:")
    print(f"  exact (power_curve derivatives=True): {med['exact']:.3f} s")
    print(f"  central differences (32 power curves): {med['fd']:.3f} s "
          f"({med['fd'] / med['exact']:.1f}x the exact)")
    print(f"  largest difference, relative to the largest entry: AEP gradient {dg:.1e}, "
          f"thrust Jacobian {dJ:.1e}")
    if not args.no_full:
        t = time.process_time()
        res = optimize_blade(case, "aep", **kw)
        cpu = time.process_time() - t
        print(f"full optimisation from the baseline blade: {res.iterations} iterations, "
              f"{res.evaluations} evaluations, {cpu:.1f} s CPU, AEP gain {100 * res.gain:+.3f} %")


if __name__ == "__main__":
    main()
