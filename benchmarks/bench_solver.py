"""Benchmark: a 1000-point TSR sweep of the flat NREL 5MW (nrel5mw_flat), bem_sheet against CCBlade.

Prints element-solves per second for each and their ratio, measured in this run.
CCBlade runs in a separate venv that has the ``wisdem`` package (``--ccblade-python``,
default ``.venv-bench/bin/python``; make it with
``python3 -m venv .venv-bench && .venv-bench/bin/pip install wisdem``), with the same
blade, polars (linear lookup) and corrections, so the Cp curves must also agree.

    python3 benchmarks/bench_solver.py [--points 1000] [--repeats 3] [--ccblade-python PATH]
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

import bem_sheet
from bem_sheet.model.airfoil import Polar


def export(case, V, rpm, pitch=None) -> dict:
    """The case for ccblade_side.py: blade, linear polars (as bem_sheet uses them after
    post-stall), switches, geometry (CCBlade's names, deg) and operating points."""
    polars = {}
    for af in case.effective_airfoils():
        assert isinstance(af, Polar)
        polars[af.name] = [af.alpha_deg.tolist(), af.cl.tolist(), af.cd.tolist()]
    names = [case.blade.airfoils[i].name for i in case.blade.airfoil_index]
    return {"r": case.blade.r_m.tolist(), "chord": case.blade.chord_m.tolist(),
            "twist": case.blade.twist_deg.tolist(), "airfoil": names, "polars": polars,
            "hub": case.rotor.hub_radius_m, "tip": case.rotor.tip_radius_m,
            "blades": case.rotor.blades, "rho": case.operating.air_density_kg_m3,
            "V": np.asarray(V).tolist(), "rpm": np.asarray(rpm).tolist(),
            **({} if pitch is None else {"pitch": np.asarray(pitch).tolist()}),
            "switches": {"tiploss": case.model.tip_loss, "hubloss": case.model.hub_loss,
                         "wakerotation": case.model.tangential_induction, "usecd": True},
            "geometry": geometry_spec(case)}


def geometry_spec(case) -> dict:
    """CCBlade's geometry arguments for ``case`` (its precurve is our prebend)."""
    rot, op, b = case.rotor, case.operating, case.blade
    g = {"precone": rot.precone_deg, "tilt": rot.tilt_deg, "yaw": op.yaw_deg,
         "shearExp": op.shear_exponent, "hubHt": rot.hub_height_m or 1000.0,
         "nSector": case.sectors}
    if b.prebend_m is not None:
        g["precurve"], g["precurveTip"] = b.prebend_m.tolist(), rot.prebend_tip_m
    if b.presweep_m is not None:
        g["presweep"], g["presweepTip"] = b.presweep_m.tolist(), rot.presweep_tip_m
    return g


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ccblade-python", default=str(Path(".venv-bench/bin/python")))
    args = ap.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        case = bem_sheet.load_case("nrel5mw_flat")
    tsr = np.linspace(3.0, 14.0, args.points)
    V = np.full(tsr.size, case.operating.wind_speed_m_s)
    rpm = tsr * V / case.rotor.tip_radius_m * 30.0 / np.pi
    n_el = case.blade.sections
    solves = tsr.size * n_el

    bem_sheet.sweep(case, tsr=tsr[:10])  # warm-up (imports, first-call costs)
    best = np.inf
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        df = bem_sheet.sweep(case, tsr=tsr)
        best = min(best, time.perf_counter() - t0)
    ours = solves / best
    print(f"bem_sheet: {tsr.size} points x {n_el} elements in {best:.4f} s "
          f"= {ours:,.0f} element-solves/s (all converged: {bool(df.converged.all())})")

    exe = Path(args.ccblade_python)
    if not exe.exists():
        print(f"CCBlade: skipped, no benchmark venv at {exe} (see the docstring)")
        return
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(export(case, V, rpm), fh)
    proc = subprocess.run([str(exe), str(Path(__file__).with_name("ccblade_side.py")), fh.name,
                           str(args.repeats)], capture_output=True, text=True)
    if proc.returncode != 0:
        print("CCBlade failed:", proc.stderr[-2000:], file=sys.stderr)
        sys.exit(1)
    cc = json.loads(proc.stdout.strip().splitlines()[-1])
    theirs = solves / cc["seconds"]
    diff = np.abs(np.array(cc["cp"]) - df.cp.to_numpy())
    print(f"CCBlade:   {tsr.size} points x {n_el} elements in {cc['seconds']:.4f} s "
          f"= {theirs:,.0f} element-solves/s")
    print(f"ratio bem_sheet / CCBlade throughput: {ours / theirs:.1f}x")
    print(f"Cp agreement: max |dCp| = {diff.max():.2e}, at TSR {tsr[diff.argmax()]:.2f}; "
          f"Cp max bem_sheet {df.cp.max():.4f}, CCBlade {max(cc['cp']):.4f}")


if __name__ == "__main__":
    main()
