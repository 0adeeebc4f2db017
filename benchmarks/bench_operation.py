"""Benchmark: a 50 x 50 Cp(TSR, pitch) surface and a 0.5 m/s power curve of the flat NREL 5MW (nrel5mw_flat),
bem_sheet against CCBlade doing the same work point by point, measured in this run.

CCBlade runs in the benchmark venv with ``wisdem`` (see bench_solver.py), with the same
blade, linear polar lookup and corrections; for the power curve it evaluates each wind
speed at fine pitch, at the speed-limited points bem_sheet searches finds the pitch of most
power (minimize_scalar, as WISDEM), above rated finds the pitch with brentq, then the rated
wind speed with brentq. Prints the times, the throughput ratio, the largest Cp difference and
both rated wind speeds.

    python3 benchmarks/bench_operation.py [--repeats 7] [--ccblade-python PATH]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from bench_solver import export  # noqa: E402  (same folder)

import bem_sheet
from bem_sheet.hawt.control import power_curve
from bem_sheet.hawt.surfaces import cp_surface


def best_of(fn, repeats: int):
    fn()
    best, out = np.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def ccblade(exe: Path, spec: dict, repeats: int) -> dict | None:
    if not exe.exists():
        return None
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(spec, fh)
    proc = subprocess.run([str(exe), str(Path(__file__).with_name("ccblade_side.py")),
                           fh.name, str(repeats)], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--ccblade-python", default=str(Path(".venv-bench/bin/python")))
    args = ap.parse_args()
    exe = Path(args.ccblade_python)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        case = bem_sheet.load_case("nrel5mw_flat")
    R, V0 = case.rotor.tip_radius_m, case.operating.wind_speed_m_s

    tsr = np.linspace(2.0, 14.0, 50)
    pitch = np.linspace(-2.0, 30.0, 50)
    t_s, surf = best_of(lambda: cp_surface(case, tsr=tsr, pitch_deg=pitch), args.repeats)
    print(f"Cp surface 50 x 50, bem_sheet: {t_s:.4f} s")
    V = np.full(surf.tsr.size, V0)
    spec = export(case, V, surf.tsr.to_numpy() * V0 / R * 30 / np.pi)
    spec["pitch"] = surf.pitch_deg.tolist()
    cc = ccblade(exe, spec, args.repeats)
    if cc:
        print(f"Cp surface 50 x 50, CCBlade:   {cc['seconds']:.4f} s; ratio "
              f"{cc['seconds'] / t_s:.1f}x; max |dCp| = "
              f"{np.max(np.abs(np.array(cc['cp']) - surf.cp.to_numpy())):.2e}")

    ctrl = case.control
    winds = np.arange(ctrl.cut_in_wind_m_s, ctrl.cut_out_wind_m_s + 1e-9, 0.5)
    t_p, curve = best_of(lambda: power_curve(case, winds), args.repeats)
    print(f"power curve {winds.size} wind speeds, bem_sheet: {t_p:.4f} s")
    spec = export(case, winds, curve.rotor_speed_rpm.to_numpy())
    spec.update({"rated_power_W": ctrl.rated_power_W, "efficiency": ctrl.drivetrain_efficiency,
                 "fine_pitch_deg": ctrl.fine_pitch_deg, "optimal_tsr": curve.attrs["optimal_tsr"],
                 "tip_radius": R, "min_rpm": ctrl.min_rotor_speed_rpm,
                 "max_rpm": ctrl.max_rotor_speed_rpm,
                 # the speed-limited points where bem_sheet searches the pitch of most power
                 "max_power": ((curve.region == 2.5) | ((curve.region == 1.5)
                                                        & (not ctrl.fix_pitch_region_1_5))
                               ).tolist()})
    cc = ccblade(exe, spec, args.repeats)
    if cc:
        print(f"power curve, CCBlade:   {cc['seconds']:.4f} s; ratio {cc['seconds'] / t_p:.1f}x;"
              f" max |dCp| = {np.max(np.abs(np.array(cc['cp']) - curve.cp.to_numpy())):.2e}; "
              f"rated wind speed {cc['rated_wind_speed_m_s']:.9f} m/s, bem_sheet "
              f"{curve.attrs['rated_wind_speed_m_s']:.9f} m/s")
    if not exe.exists():
        print(f"CCBlade: skipped, no benchmark venv at {exe} (see bench_solver.py)")


if __name__ == "__main__":
    main()
