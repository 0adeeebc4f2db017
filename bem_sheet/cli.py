"""The ``bem-sheet`` command line.

Bad input exits with status 2 and one message on stderr, never a traceback.

Only numpy and the standard library are imported here; each command imports what it uses
(scipy, pandas, openpyxl, matplotlib come with the bem_sheet modules that need them), so
``--help`` and ``cases`` answer at once (``benchmarks/bench_cli.py``).

Work is bounded before it starts: every START:STOP:STEP range gives at most
:data:`MAX_RANGE_POINTS` points, a sweep or Cp surface at most :data:`MAX_GRID_POINTS`
operating points, and JSON or table output at most :data:`MAX_OUTPUT_ROWS` rows.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import signal
import sys
import unicodedata
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from . import progress
from ._version import __version__
from .errors import BemSheetError, InputError, InternalError
from .fileio import atomic_write_text, check_writable, frame_to_csv, write_error

PROG = "bem-sheet"

#: Most points one START:STOP:STEP range may give (--tsr, --wind-speed, --pitch, --wind, --x).
MAX_RANGE_POINTS = 10_000
#: Most operating points of one sweep or Cp surface (TSRs or wind speeds x pitch angles).
MAX_GRID_POINTS = 200_000
#: Most rows (curve points, operating points, streamtube discs) of one JSON or table output:
#: at about 30 bytes a value and at most 16 columns, under 25 MB of text and 0.5 GB of memory
#: while it is formatted (CSV is bounded by the caps on points and discs alone).
MAX_OUTPUT_ROWS = 50_000
#: Sweeps and power curves of at least this many element solves show a progress bar.
PROGRESS_MIN_POINTS = 2000


def _bounds_text(low: float | None, high: float | None, low_open: bool) -> str:
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low:g}, {high:g}]"
    if low is not None:
        return f"{'>' if low_open else '>='} {low:g}"
    return f"<= {high:g}"


def parse_range(text: str, name: str, *, low: float | None = None, high: float | None = None,
                low_open: bool = False, what: str = "values", unit: str = "") -> np.ndarray:
    """START:STOP:STEP (STOP included when on the grid), or a single number.

    ``low``/``high`` bound every value (``low_open``: ``low`` itself excluded); a range of
    more than :data:`MAX_RANGE_POINTS` points is refused before any work, naming the flag,
    the count and the cap.
    """
    parts = text.split(":")
    try:
        nums = [float(p) for p in parts]
    except ValueError:
        raise InputError("expected START:STOP:STEP or a number", key=name, value=text) from None
    if len(nums) not in (1, 3):
        raise InputError("expected START:STOP:STEP", key=name, value=text)
    if len(nums) == 3 and (not all(math.isfinite(v) for v in nums) or nums[2] <= 0
                           or nums[1] < nums[0]):
        raise InputError("need finite numbers, STEP > 0 and STOP >= START", key=name, value=text)
    if not all(math.isfinite(v) for v in nums):
        raise InputError("need a finite number", key=name, value=text)
    span = 0.0
    if len(nums) == 3:  # the count first: a huge range is refused as such
        start, stop, step = nums
        with np.errstate(over="ignore", invalid="ignore"):
            span = (stop - start) / step  # may overflow to inf for a huge range or a tiny step
        if not np.isfinite(span) or span + 1 > MAX_RANGE_POINTS:
            count = f"{math.floor(span + 1e-9) + 1:,}" if np.isfinite(span) else "more than 1e308"
            raise InputError(f"too many points: the range gives {count}; at most "
                             f"{MAX_RANGE_POINTS:,} per range", key=name, value=text)
    for v in (nums if len(nums) == 1 else nums[:2]):
        below = low is not None and (v < low or (low_open and v == low))
        if below or (high is not None and v > high):
            u = f" {unit}" if unit else ""
            raise InputError(f"{what} must be {_bounds_text(low, high, low_open)}{u} "
                             f"({v:g} is not)", key=name, value=text)
    if len(nums) == 1:
        return np.array(nums)
    count = int(np.floor(span + 1e-9)) + 1
    # the grid as the user wrote it: START + i STEP rounded to the digits of the inputs, so
    # 4:8:2 gives 4.0, 6.0, 8.0 (not 7.999999999999998)
    return grid_as_written(start, step, count)


def _check_grid(points: int, flags: str) -> None:
    """Refuse a sweep or surface of more than :data:`MAX_GRID_POINTS` operating points."""
    if points > MAX_GRID_POINTS:
        raise InputError(f"too many operating points: {points:,}; at most {MAX_GRID_POINTS:,}",
                         key=flags, show_value=False)


def _check_rows(args: argparse.Namespace, rows: int, what: str) -> None:
    """Refuse, before the work, a JSON or table output of more than :data:`MAX_OUTPUT_ROWS`
    rows."""
    fmt = getattr(args, "format", None) or "table"
    if fmt in ("json", "table") and rows > MAX_OUTPUT_ROWS:
        raise InputError(f"{'JSON' if fmt == 'json' else 'a table'} of {rows:,} rows ({what}); "
                         f"at most {MAX_OUTPUT_ROWS:,} rows: use fewer points or --format csv",
                         key=f"--format {fmt}", show_value=False)


def grid_as_written(start: float, step: float, count: int) -> np.ndarray:
    """START + i STEP, i = 0..count-1, each rounded to 12 significant digits of the grid's
    scale, so that decimal inputs give the decimal values the user typed."""
    x = start + step * np.arange(count)
    scale = max(abs(start), abs(start + step * (count - 1)), abs(step))
    if scale == 0:
        return x
    digits = 12 - int(np.floor(np.log10(scale)))
    return np.round(x, digits) if 0 <= digits <= 300 else x


def _json_default(v: Any) -> Any:
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(f"not JSON serialisable: {type(v)}")


def _finite_or_null(obj: Any) -> Any:
    """Replace NaN and infinities (which JSON cannot hold) by None, recursively."""
    if isinstance(obj, dict):
        return {k: _finite_or_null(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite_or_null(v) for v in obj]
    if isinstance(obj, (float, np.floating)) and not np.isfinite(obj):
        return None
    if isinstance(obj, np.ndarray):
        return _finite_or_null(obj.tolist())
    return obj


def to_json(obj: Any) -> str:
    """JSON text; numbers that are not finite are written as null."""
    return json.dumps(_finite_or_null(obj), indent=2, default=_json_default,
                      allow_nan=False) + "\n"


def _show(v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return f"{v:.6g}"
    return str(v)


def _emit(text: str, output: str | None, force: bool = False) -> None:
    if output:
        atomic_write_text(output, text, force=force)
        print(f"{PROG}: wrote {output}", file=sys.stderr)
    else:
        try:
            sys.stdout.write(text)
            sys.stdout.flush()
        except OSError as exc:
            if isinstance(exc, BrokenPipeError):
                raise
            raise write_error(Path("<standard output>"), exc) from None


_PACKAGE_DIR = Path(__file__).resolve().parent
_FP_WARNING = re.compile(r"(overflow|underflow|divide by zero|invalid value) encountered in")


def _warning_text(w: warnings.WarningMessage) -> str:
    """One line for a caught warning. numpy's floating-point warnings ("overflow encountered
    in power") are never shown raw: they name the place in bem_sheet and say what it means."""
    text = " ".join(str(w.message).split())
    m = _FP_WARNING.search(text)
    if issubclass(w.category, RuntimeWarning) and m:
        where = Path(w.filename)
        try:
            shown = f"bem_sheet/{where.resolve().relative_to(_PACKAGE_DIR).as_posix()}"
        except (ValueError, OSError):
            shown = where.name
        return (f"a floating-point {m.group(1)} in {shown} line {w.lineno}: some values of this "
                "result may be infinite or undefined; please report it with the command you "
                "ran")
    return text


def _warnings_of(args: argparse.Namespace, own: Sequence[str] = ()) -> list[str]:
    """The command's own warnings, then every warning caught so far, each once: what is
    printed on stderr and what JSON outputs list under ``warnings``."""
    out: list[str] = []
    for text in [*own, *(_warning_text(w) for w in getattr(args, "caught", None) or [])]:
        text = " ".join(str(text).split())
        if text not in out:
            out.append(text)
    return out


def _print_warnings(args: argparse.Namespace, texts: Sequence[str]) -> None:
    """Print the warnings not yet printed on stderr (none with --quiet)."""
    printed = args.__dict__.setdefault("printed_warnings", set())
    for text in texts:
        if text in printed:
            continue
        printed.add(text)
        if not getattr(args, "quiet", False):
            print(f"{PROG}: warning: {text}", file=sys.stderr)


def _finish(text: str, args: argparse.Namespace, warnings_: Sequence[str] = ()) -> int:
    """Print the command's warnings on stderr, then its output (to -o FILE or stdout)."""
    _print_warnings(args, _warnings_of(args, warnings_))
    _emit(text, args.output, args.force)
    return 0


#: Characters refused in an output file name: C0 and C1 controls, DEL, line and paragraph
#: separators, and the bidirectional overrides that make a name display as another.
_BIDI = set("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")


def check_output_name(name: str, flag: str = "-o") -> None:
    """Refuse an output name holding a control character (a newline would split the
    "wrote" line, a carriage return overwrite it)."""
    for ch in name:
        if unicodedata.category(ch) in ("Cc", "Zl", "Zp") or ch in _BIDI:
            raise InputError(f"the file name holds the control character U+{ord(ch):04X}; "
                             "use a name without it", key=flag, value=name)


#: The -o suffixes cp-surface writes: a ROSCO performance file, or CSV.
CP_SURFACE_SUFFIXES = (".txt", ".csv")


def _check_output(args: argparse.Namespace) -> None:
    """Refuse, before any work is done, an -o name with a control character, an existing
    -o file without --force and a cp-surface -o that is neither .txt nor .csv."""
    out = getattr(args, "output", None)
    if isinstance(out, str):
        check_output_name(out)
        if args.command == "cp-surface" and Path(out).suffix.lower() not in CP_SURFACE_SUFFIXES:
            raise InputError("cp-surface writes a ROSCO performance file (.txt) or CSV (.csv); "
                             "name the file so", key="-o", value=out)
    if getattr(args, "stdout_or_file", False) and args.output:
        check_writable(Path(args.output), force=getattr(args, "force", False))


def _progress_bar(total: int, label: str = "solving") -> Callable[[int, int], None] | None:
    """A progress(done, total) callback for the solver APIs when the work is long enough
    (``total`` element solves or points) and stderr is a terminal, else None."""
    if total < PROGRESS_MIN_POINTS:
        return None
    return progress.callback(label, unit="points")


# --------------------------------------------------------------------------- commands


def _geometry_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """--yaw, --shear, --precone, --tilt, --hub-height as case overrides (section 7)."""
    out: dict[str, Any] = {}
    for flag, key in (("yaw", "yaw_deg"), ("shear", "shear_exponent"),
                      ("precone", "precone_deg"), ("tilt", "tilt_deg"),
                      ("hub_height", "hub_height_m"), ("stall_delay", "stall_delay"),
                      ("skew_correction", "skew_correction")):
        value = getattr(args, flag, None)
        if value is not None:
            out[key] = value
    return out


def _add_geometry_flags(s: argparse.ArgumentParser) -> None:
    s.add_argument("--yaw", type=float, metavar="DEG", help="yaw angle, deg (-60..60)")
    s.add_argument("--shear", type=float, metavar="ALPHA", help="power-law shear exponent "
                   "(needs the case's hub height, or --hub-height)")
    s.add_argument("--precone", type=float, metavar="DEG", help="precone, deg (CCBlade's sign)")
    s.add_argument("--tilt", type=float, metavar="DEG", help="shaft tilt, deg")
    s.add_argument("--hub-height", type=float, metavar="M", help="hub height, m")
    _add_model_flags(s)


def _add_model_flags(s: argparse.ArgumentParser) -> None:
    """--stall-delay, --skew-correction: the [model] switches of docs/theory.md section 9."""
    s.add_argument("--stall-delay", choices=["none", "snel", "du-selig", "chaviaropoulos-hansen"],
                   help="rotational augmentation of the polars ([model] stall_delay; "
                   "docs/theory.md section 9)")
    s.add_argument("--skew-correction", choices=["none", "pitt-peters"],
                   help="azimuthal induction in yaw and tilt ([model] skew_correction; "
                   "docs/theory.md section 9)")


def cmd_solve(args: argparse.Namespace) -> int:
    from .hawt.api import solve

    overrides: dict[str, Any] = {}
    if args.wind_speed is not None:
        overrides["wind_speed_m_s"] = args.wind_speed
    if args.rpm is not None:
        overrides["rotor_speed_rpm"] = args.rpm
    if args.omega is not None:
        overrides["omega_rad_s"] = args.omega
    if args.pitch is not None:
        overrides["pitch_deg"] = args.pitch
    if args.solver is not None:
        overrides["solver"] = args.solver
    overrides.update(_geometry_overrides(args))
    result = solve(args.case, **overrides)
    if args.format == "json":
        text = to_json({**result.to_dict(), "warnings": _warnings_of(args, result.warnings)})
    elif args.format == "csv":
        text = frame_to_csv(result.table2)
    else:
        t2 = result.table2[["section", "r_m", "a", "a_prime", "phi_deg", "alpha_deg",
                            "v_rel_m_s", "cl", "cd", "cn", "ct", "F", "a_new", "error",
                            "thrust_N", "torque_Nm", "converged"]]
        text = "\n".join([
            result.case.title or "(untitled case)",
            "",
            "Table 1: Independent Parameters",
            *(f"  {k:<20} {_show(v)}" for k, v in result.table1.iloc[0].items()),
            "",
            "Table 2: Dependent Parameters",
            t2.to_string(index=False, float_format=lambda x: f"{x:.6g}"),
            "",
            "Table 3: Performance Parameters",
            result.table3.to_string(index=False, float_format=lambda x: f"{x:.6g}"),
            "",
        ])
    return _finish(text, args, result.warnings)


def _tsr_range(text: str, flag: str = "--tsr") -> np.ndarray:
    from .inputs.case import MAX_TIP_SPEED_RATIO

    return parse_range(text, flag, low=0.0, high=MAX_TIP_SPEED_RATIO, low_open=True,
                       what="tip speed ratios")


def _pitch_range(text: str) -> np.ndarray:
    return parse_range(text, "--pitch", low=-90.0, high=90.0, what="pitch angles", unit="deg")


def cmd_sweep(args: argparse.Namespace) -> int:
    from .hawt.api import sweep
    from .inputs.case import MAX_WIND_SPEED_M_S, load_case

    kwargs: dict[str, Any] = {}
    if (args.tsr is None) == (args.wind_speed is None):
        raise InputError("give --tsr START:STOP:STEP or --wind-speed START:STOP:STEP",
                         key="sweep")
    if args.tsr is not None:
        kwargs["tsr"] = _tsr_range(args.tsr)
        n, flags = kwargs["tsr"].size, "--tsr"
    else:
        kwargs["wind_speed"] = parse_range(args.wind_speed, "--wind-speed", low=0.0,
                                           high=MAX_WIND_SPEED_M_S, low_open=True,
                                           what="wind speeds", unit="m/s")
        n, flags = kwargs["wind_speed"].size, "--wind-speed"
    if args.pitch is not None:
        kwargs["pitch_deg"] = _pitch_range(args.pitch)
        n *= kwargs["pitch_deg"].size
        flags += " x --pitch"
    _check_grid(n, flags)
    _check_rows(args, n, f"{flags} points")
    case = load_case(args.case)
    overrides = {}
    if args.solver is not None:
        overrides["solver"] = args.solver
    overrides.update(_geometry_overrides(args))
    df = sweep(case, progress=_progress_bar(n, "sweep"), **kwargs, **overrides)
    own = df.attrs.get("warnings", [])
    if args.format == "json":
        text = to_json({"title": case.title, "points": df.to_dict(orient="records"),
                        "warnings": _warnings_of(args, own)})
    elif args.format == "csv":
        text = frame_to_csv(df)
    else:
        text = df.to_string(index=False, float_format=lambda x: f"{x:.6g}") + "\n"
    return _finish(text, args, own)


def cmd_power_curve(args: argparse.Namespace) -> int:
    from .hawt.control import power_curve
    from .hawt.energy import aep
    from .inputs.case import MAX_WIND_SPEED_M_S, load_case

    V = parse_range(args.wind, "--wind", low=0.0, high=MAX_WIND_SPEED_M_S,
                    what="wind speeds", unit="m/s") if args.wind else None
    n = V.size if V is not None else 0
    _check_rows(args, n, "--wind points")
    case = load_case(args.case)
    site = getattr(case, "site", None)  # [site]: the defaults of --mean-wind and --weibull-k
    if args.mean_wind is None and site is not None and site.mean_wind_m_s is not None:
        args.mean_wind = site.mean_wind_m_s
    if args.mean_wind is not None and args.weibull_k is None and site is not None:
        args.weibull_k = site.weibull_k
    if (args.mean_wind is None) and args.weibull_k is not None:
        raise InputError("--weibull-k needs --mean-wind (or the case's [site] mean_wind_m_s)",
                         key="--weibull-k", value=args.weibull_k)
    if _geometry_overrides(args):  # --stall-delay, --skew-correction
        case = case.with_overrides(**_geometry_overrides(args))
    df = power_curve(case, V, progress=_progress_bar(n * case.blade.sections // 20,
                                                     "power curve"))
    energy = None
    if args.mean_wind is not None:
        # the Weibull CDF 1 - exp(-(V/A)^k) at a tiny mean wind overflows (V/A)^k to inf,
        # whose exp(-inf) = 0 is the exact limit: not worth a warning
        with np.errstate(over="ignore", under="ignore"):
            energy = aep(df, mean_wind_m_s=args.mean_wind,
                         weibull_k=2.0 if args.weibull_k is None else args.weibull_k)
    rated = df.attrs["rated_wind_speed_m_s"]
    own = df.attrs.get("warnings", [])
    if args.format == "json":
        out: dict[str, Any] = {"curve": df.to_dict(orient="records"),
                               "rated_wind_speed_m_s": rated,
                               "optimal_tsr": df.attrs["optimal_tsr"],
                               "warnings": _warnings_of(args, own)}
        if energy is not None:
            out.update({"aep_MWh": energy.aep_MWh, "capacity_factor": energy.capacity_factor,
                        "mean_wind_m_s": energy.mean_wind_m_s, "weibull_k": energy.weibull_k})
        text = to_json(out)
    elif args.format == "csv":
        text = frame_to_csv(df)
    else:
        head = [case.title or "(untitled case)",
                f"rated wind speed {_show(rated) if rated is not None else 'not reached'} m/s, "
                f"optimal TSR {_show(df.attrs['optimal_tsr'])}"]
        if energy is not None:
            head.append(f"AEP {energy.aep_MWh:,.1f} MWh, capacity factor "
                        f"{energy.capacity_factor:.4f} (mean wind {energy.mean_wind_m_s:g} m/s, "
                        f"Weibull k {energy.weibull_k:g})")
        text = "\n".join(head) + "\n\n" + df.to_string(
            index=False, float_format=lambda x: f"{x:.6g}") + "\n"
    return _finish(text, args, own)


def cmd_cp_surface(args: argparse.Namespace) -> int:
    from .hawt.surfaces import cp_surface
    from .inputs.case import load_case
    from .inputs.rosco import write_rosco

    tsr = _tsr_range(args.tsr)
    pitch = _pitch_range(args.pitch)
    _check_grid(tsr.size * pitch.size, "--tsr x --pitch")
    case = load_case(args.case)
    surface = cp_surface(case, tsr=tsr, pitch_deg=pitch,
                         progress=progress.callback("Cp surface", unit="points"))
    _print_warnings(args, _warnings_of(args, surface.attrs.get("warnings", [])))
    out = args.output
    if out is None:
        text = frame_to_csv(surface)
        _emit(text, None)
    elif Path(out).suffix.lower() == ".csv":
        _emit(frame_to_csv(surface), out, args.force)
    else:
        write_rosco(surface, out, title=case.title or "bem_sheet", force=args.force)
        print(f"{PROG}: wrote {out}", file=sys.stderr)
    return 0


def cmd_design(args: argparse.Namespace) -> int:
    from .api import design_rotor
    from .inputs.case_writer import write_design_case

    if args.output is None and args.format is None:
        args.format = "table"  # as solve does: without -o, the table on stdout
    if args.output is not None:
        check_writable(Path(args.output), force=args.force)
    d = design_rotor(blades=args.blades, tip_radius_m=args.radius, design_tsr=args.tsr,
                     airfoil=args.airfoil, sections=args.sections, hub_radius_m=args.hub_radius,
                     method=args.method, cl_design=args.cl, alpha_design_deg=args.alpha,
                     max_chord_m=args.max_chord)
    if args.output is not None:
        path = write_design_case(d, args.output, force=args.force)
        print(f"{PROG}: wrote {path} and {path.with_name(path.stem + '_blade.csv').name}",
              file=sys.stderr)
    texts = _warnings_of(args)
    _print_warnings(args, texts)
    if args.format == "json":
        _emit(to_json({"method": d.method, "design_tsr": d.design_tsr,
                       "cl_design": d.cl_design, "alpha_design_deg": d.alpha_design_deg,
                       "stations": d.table.to_dict(orient="records"), "warnings": texts}), None)
    elif args.format == "csv":
        _emit(frame_to_csv(d.table), None)
    elif args.format == "table":
        _emit(f"{d.case.title}; design C_L {d.cl_design:.6g} at alpha "
              f"{d.alpha_design_deg:.6g} deg\n" + d.table.to_string(
                  index=False, float_format=lambda x: f"{x:.6g}") + "\n", None)
    return 0


def cmd_optimize(args: argparse.Namespace) -> int:
    from .hawt.optimize import optimize_blade
    from .inputs.case import load_case
    from .inputs.case_writer import airfoil_specs as _airfoil_specs  # seam: S2 renames the call
    from .inputs.case_writer import write_case

    out = Path(args.output)
    if out.suffix.lower() != ".toml":
        raise InputError("the case file name must end in .toml", key="-o", value=args.output)
    for p in (out, out.with_name(out.stem + "_blade.csv")):  # before any work
        check_writable(p, force=args.force)
    if args.weibull_k is not None and args.mean_wind is None and args.objective == "cp":
        raise InputError("--weibull-k goes with --objective aep", key="--weibull-k",
                         value=args.weibull_k)
    case = load_case(args.case)
    _airfoil_specs(case)  # a case whose airfoils cannot be written is refused now
    res = optimize_blade(case, args.objective, mean_wind_m_s=args.mean_wind,
                         weibull_k=args.weibull_k, max_chord_m=args.max_chord,
                         max_thrust_N=args.max_thrust, thrust_ratio=args.thrust_ratio,
                         max_tip_speed_m_s=args.max_tip_speed,
                         control_points=args.control_points, optimize_tsr=args.optimize_tsr,
                         max_iterations=args.max_iterations)
    if not res.settings["feasible"]:
        worst = res.constraints.loc[res.constraints.margin.idxmin()]
        raise InputError(f"the optimiser ended without meeting the constraints (none "
                         f"written): {worst.constraint} is {worst.value:.6g} against the limit "
                         f"{worst.limit:.6g} after {res.iterations} iterations "
                         f"({res.message.split('; ')[-1]}); relax the limits or give more "
                         "--max-iterations", key="optimize", show_value=False)
    col = res.objective_column
    f = res.figures.set_index("rotor")
    write_case(res.case, out, force=args.force, comments=(
        f"Optimised by bem_sheet (bem-sheet optimize, objective {args.objective}) from "
        f"{case.path or case.title}",
        f"{col}: baseline {f.loc['baseline', col]:.8g}, optimum {f.loc['optimum', col]:.8g}; "
        f"max thrust {f.loc['baseline', 'max_thrust_N']:.8g} -> "
        f"{f.loc['optimum', 'max_thrust_N']:.8g} N"))
    print(f"{PROG}: wrote {out} and {out.stem}_blade.csv", file=sys.stderr)
    lines = [f"{res.case.title}: {res.message} after {res.iterations} iterations "
             f"({res.evaluations} evaluations)",
             f"{col}: baseline {f.loc['baseline', col]:.6g}, optimum {f.loc['optimum', col]:.6g} "
             f"({100 * res.gain:+.3f} %)", "",
             res.constraints.to_string(index=False, float_format=lambda x: f"{x:.6g}")]
    _print_warnings(args, _warnings_of(args))
    _emit("\n".join(lines) + "\n", None)
    return 0


def cmd_workbook(args: argparse.Namespace) -> int:
    from .sheets.workbook import DEFAULT_OUTPUT, write_workbook

    if args.sweep_points < 2 or args.sweep_points > 2000:
        raise InputError("must be a whole number in [2, 2000]", key="--sweep-points",
                         value=args.sweep_points)
    out = args.output
    if out is None:
        out = DEFAULT_OUTPUT if args.case is None else f"{Path(args.case).stem}.xlsx"
    check_output_name(str(out))
    case = args.case
    if _geometry_overrides(args):  # --stall-delay, --skew-correction (sheets/bem.py cells)
        from .inputs.case import load_case

        case = load_case(case or "swift_example1").with_overrides(**_geometry_overrides(args))
    with progress.task(f"writing {Path(out).name} ({args.iteration})"):
        path = write_workbook(case, out, iteration=args.iteration, force=args.force,
                              sweep_points=args.sweep_points, template=args.template,
                              jacobian=not args.no_jacobian)
    print(f"{PROG}: wrote {path}", file=sys.stderr)
    return 0


def cmd_vawt(args: argparse.Namespace) -> int:
    if args.model == "dmst":
        return _vawt_dmst(args)
    if args.detail:
        raise InputError("the per-streamtube table is the streamtube model's: add --model dmst",
                         key="--detail", show_value=False)
    from .vawt import load_vawt_case

    x = parse_range(args.x, "--x", low=0.0, what="tip speed ratios") if args.x else None
    _check_rows(args, x.size if x is not None else 0, "--x points")
    rotor = load_vawt_case(args.case or "beans_base")
    if args.azimuth is not None:
        df = rotor.azimuthal(args.azimuth)
    else:
        df = rotor.curve(x)
    summary = rotor.summary()
    texts = _warnings_of(args)
    if args.format == "json":
        out = {"model": "beans", **summary}
        if args.azimuth is not None:
            out["azimuthal"] = df.to_dict(orient="records")
        else:
            out["curve"] = [{"x": float(r.x), "cp": float(r.cp), "valid": bool(r.valid)}
                            for r in df.itertuples()]
        out["warnings"] = texts
        text = to_json(out)
    elif args.format == "csv":
        text = frame_to_csv(df)
    else:
        def f(v: Any) -> str:
            return "none" if v is None else f"{v:.6g}"

        head = [summary["title"] or "(untitled)",
                f"blades {rotor.blades}, c/r {rotor.chord_ratio:g}, phi_m {rotor.phi_m_deg:g} deg, "
                f"h/r {rotor.height_ratio:.6g}, gamma {rotor.gamma:.6g}, A/r^2 {rotor.area_r2:.6g}",
                f"SL {rotor.airfoil.lift_slope_per_rad:.6g} /rad, CD {rotor.airfoil.drag_coefficient:.6g}"
                f" ({rotor.airfoil.source}); beta {rotor.beta:.6g}, delta {rotor.delta:.6g}",
                "K = " + ", ".join(f"{k:.6g}" for k in rotor.K) + f" ({summary['constants']})",
                f"Cp_max {f(summary['cp_max'])} at x_m {f(summary['x_at_cp_max'])}; cut-in x_0 "
                f"{f(summary['x_cut_in'])}; a reaches 1 at x {f(summary['x_limit_a_equals_1'])}",
                ""]
        text = "\n".join(head) + df.to_string(index=False, float_format=lambda v: f"{v:.6g}") + "\n"
    return _finish(text, args, texts)


def _vawt_dmst(args: argparse.Namespace) -> int:
    """``vawt --model dmst``: the double-multiple streamtube model's curve (and tubes)."""
    from .vawt.dmst import dmst, load_dmst_case

    if args.azimuth is not None:
        raise InputError("--azimuth is Beans' closed form; the streamtube model gives the "
                         "per-streamtube table with --detail", key="--azimuth",
                         show_value=False)
    x = parse_range(args.x, "--x", low=0.0, low_open=True, what="tip speed ratios") if args.x \
        else np.round(np.arange(1.0, 10.001, 0.25), 10)
    _check_rows(args, x.size, "--x points")
    rotor = load_dmst_case(args.case or "sandia_5m")
    if args.detail:
        _check_rows(args, x.size * rotor.slices * rotor.streamtubes,
                         f"--detail: {x.size:,} tip speed ratios x {rotor.slices} slices x "
                         f"{rotor.streamtubes} discs")
    with progress.task(f"DMST: {x.size} tip speed ratios x {rotor.slices} slices x "
                       f"{rotor.streamtubes} discs"):
        res = dmst(rotor, x)
    curve = res.curve
    best = curve.loc[curve.cp.idxmax()]
    warnings_ = []
    if not curve.converged.all():
        warnings_.append(f"{int((~curve.converged).sum())} of {len(curve)} tip speed ratios have "
                         "unconverged streamtubes (column unconverged_tubes)")
    if curve.reynolds_clamped.any():
        warnings_.append("some local Reynolds numbers lie outside the airfoil's blocks: the "
                         "nearest block was used (column reynolds_clamped)")
    summary = {"model": "dmst", "title": rotor.title, "blades": rotor.blades,
               "shape": rotor.shape, "equatorial_radius_m": rotor.radius_m,
               "chord_m": rotor.chord_m, "rotor_speed_rpm": rotor.rotor_speed_rpm,
               "swept_area_m2": rotor.swept_area_m2, "slices": rotor.slices,
               "streamtubes": rotor.streamtubes, "dynamic_stall": rotor.dynamic_stall,
               "high_induction": rotor.high_induction, "cp_max": float(best.cp),
               "x_at_cp_max": float(best.x)}
    warnings_ = _warnings_of(args, warnings_)
    if args.format == "json":
        out = {**summary, "curve": curve.to_dict(orient="records"), "warnings": warnings_}
        if args.detail:
            out["tubes"] = res.tubes.to_dict(orient="records")
        text = to_json(out)
    elif args.format == "csv":
        text = frame_to_csv(res.tubes if args.detail else curve)
    else:
        head = [rotor.title or "(untitled)",
                f"DMST: {rotor.blades} blades, {rotor.shape}, R {rotor.radius_m:g} m, chord "
                f"{rotor.chord_m:g} m, {rotor.rotor_speed_rpm:g} rpm, A {rotor.swept_area_m2:.6g} "
                f"m^2; {rotor.slices} slices x {rotor.streamtubes} streamtubes; dynamic stall "
                f"{rotor.dynamic_stall}; high induction {rotor.high_induction}",
                f"Cp_max {best.cp:.6g} at x {best.x:.6g}", ""]
        body = (res.tubes if args.detail else curve).to_string(
            index=False, float_format=lambda v: f"{v:.6g}")
        text = "\n".join(head) + body + "\n"
    return _finish(text, args, warnings_)


def cmd_report(args: argparse.Namespace) -> int:
    from .report import REPORTS, write_reports

    if args.list:
        for name in REPORTS:
            print(name)
        return 0
    names = list(args.names or ["all"])
    if names == ["all"]:
        names = list(REPORTS)
    for n in names:
        if n not in REPORTS:
            raise InputError(f"no such report; available: {', '.join(REPORTS)}", key="report",
                             value=n)
    outdir = Path(args.output)
    if not args.force:  # before any work: a report folder that holds files is not replaced
        for n in names:
            folder = outdir / n
            if folder.is_dir() and any(folder.iterdir()):
                raise InputError("the report folder exists and holds files; pass --force to "
                                 "replace them", source=folder)
    written: list[Path] = []
    for n in progress.iterate(names, "reports", unit="reports"):
        written += write_reports([n], outdir)
    folders = sorted({str(p.parent) for p in written})
    print(f"{PROG}: wrote {len(written)} files in {', '.join(folders)}", file=sys.stderr)
    return 0


def cmd_assignment(args: argparse.Namespace) -> int:
    from .course.assignment import generate, parse_vary

    res = generate(args.case, args.roster, args.output, vary=parse_vary(args.vary), seed=args.seed,
                   sheet=args.sheet, force=args.force)
    print(f"{PROG}: wrote {len(res.students)} student workbooks and answer keys, answers.csv, "
          f"answers.xlsx and manifest.json in {res.folder}", file=sys.stderr)
    return 0


def cmd_grade(args: argparse.Namespace) -> int:
    from .course.grading import grade

    results = grade(args.key_dir, args.submissions_dir, args.output, rtol=args.rtol,
                    force=args.force)
    graded = [r for r in results if r.status == "graded"]
    mean = sum(r.score_pct for r in graded) / len(graded) if graded else 0.0
    others = {s: sum(r.status == s for r in results) for s in ("missing", "unreadable",
                                                              "unrelated")}
    print(f"{PROG}: graded {len(graded)} of {len(results)} students (mean {mean:.1f} %; "
          + ", ".join(f"{k} {v}" for k, v in others.items()) + f"); wrote {args.output} and "
          f"{Path(args.output).with_suffix('.csv')}", file=sys.stderr)
    return 0


def cmd_cases(args: argparse.Namespace) -> int:
    import tomllib

    from .resources import templates_dir

    rows = []
    for path in sorted(templates_dir().glob("*.toml")):  # the package's own files, read directly
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        kind = "vawt" if "vawt" in data else "hawt"
        rows.append((path.stem, kind, str(data.get("title", ""))))
    width = max(len(r[0]) for r in rows)
    for name, kind, title in rows:
        print(f"{name:<{width}}  {kind}  {title}")
    return 0


class Parser(argparse.ArgumentParser):
    """argparse with two changes: a value that starts with a minus sign and a digit or a
    point (``--pitch -2:2:1``, ``--yaw -1e1``) is a value, not an option; and a usage error
    is one line on stderr (exit 2), naming the command, not the five-line usage."""

    def __init__(self, *a: Any, **kw: Any) -> None:
        super().__init__(*a, **kw)
        # argparse's own test (private, present in 3.11-3.13) takes "-5" and "-.5" only
        self._negative_number_matcher = re.compile(r"^-(\d|\.\d)")

    def error(self, message: str) -> NoReturn:
        command = self.prog[len(PROG):].strip()
        where = f"{command}: " if command else ""
        self.exit(2, f"{PROG}: error: {where}{' '.join(message.split())} (see "
                     f"'{self.prog} --help')\n")


#: Help text of --solver (solve and sweep).
SOLVER_HELP = ("bracket (default: Ning's residual in the inflow angle, solved by a bracketing "
               "root finder; always converges) or fixed-point (Swift's spreadsheet iteration "
               "on a, a')")


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog=PROG, description=(
        "Blade-element momentum rotor aerodynamics as live Excel workbooks "
        "(Swift's Glauert BEM spreadsheet; Beans' closed-form Darrieus model)."))
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="print no warnings and no progress (errors still print)")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("solve", help="solve one operating point of a HAWT case")
    s.add_argument("case", help="case file (TOML) or bundled case name")
    s.add_argument("--wind-speed", type=float, metavar="V", help="wind speed, m/s")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--rpm", type=float, metavar="N", help="rotor speed, rpm")
    g.add_argument("--omega", type=float, metavar="W", help="rotor speed, rad/s")
    s.add_argument("--pitch", type=float, metavar="DEG", help="blade pitch, deg")
    s.add_argument("--solver", choices=["bracket", "fixed-point"], help=SOLVER_HELP)
    _add_geometry_flags(s)
    s.add_argument("--format", choices=["table", "csv", "json"], default="table")
    s.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    s.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    s.set_defaults(func=cmd_solve, stdout_or_file=True)

    s = sub.add_parser("sweep", help="Cp, Ct against tip speed ratio or wind speed")
    s.add_argument("case", help="case file (TOML) or bundled case name")
    s.add_argument("--tsr", metavar="START:STOP:STEP")
    s.add_argument("--wind-speed", metavar="START:STOP:STEP", help="m/s, at the case's rpm")
    s.add_argument("--pitch", metavar="DEG or START:STOP:STEP")
    s.add_argument("--solver", choices=["bracket", "fixed-point"], help=SOLVER_HELP)
    _add_geometry_flags(s)
    s.add_argument("--format", choices=["table", "csv", "json"], default="table")
    s.add_argument("-o", "--output", metavar="FILE")
    s.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    s.set_defaults(func=cmd_sweep, stdout_or_file=True)

    s = sub.add_parser("power-curve", help="power curve under the case's [control], and AEP")
    s.add_argument("case", help="case file (TOML, with a [control] table) or bundled case name")
    s.add_argument("--wind", metavar="START:STOP:STEP", help="wind speeds, m/s (default: cut-in "
                   "to cut-out by 0.5)")
    s.add_argument("--mean-wind", type=float, metavar="V", help="annual mean wind speed, m/s: "
                   "adds AEP and capacity factor (default: the case's [site] mean_wind_m_s)")
    s.add_argument("--weibull-k", type=float, metavar="K", help="Weibull shape (default: the "
                   "case's [site] weibull_k, else 2, Rayleigh)")
    s.add_argument("--format", choices=["table", "csv", "json"], default="table")
    s.add_argument("-o", "--output", metavar="FILE")
    s.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    _add_model_flags(s)
    s.set_defaults(func=cmd_power_curve, stdout_or_file=True)

    s = sub.add_parser("cp-surface", help="Cp, Ct, Cq against TSR and pitch (ROSCO Cp_Ct_Cq.txt "
                       "or CSV)")
    s.add_argument("case", help="case file (TOML) or bundled case name")
    s.add_argument("--tsr", required=True, metavar="A:B:S")
    s.add_argument("--pitch", required=True, metavar="A:B:S", help="deg (write --pitch=-5:10:1 "
                   "for a negative start)")
    s.add_argument("-o", "--output", metavar="FILE.txt|FILE.csv", help="a ROSCO performance file "
                   "(.txt) or CSV (default: CSV on stdout)")
    s.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    s.set_defaults(func=cmd_cp_surface, stdout_or_file=True)

    s = sub.add_parser("design", help="design the ideal blade (Betz, Schmitz, Glauert with tip "
                       "loss and drag) and write it as a case file")
    s.add_argument("--blades", type=int, required=True, metavar="B")
    s.add_argument("--radius", type=float, required=True, metavar="R", help="tip radius, m")
    s.add_argument("--tsr", type=float, required=True, metavar="L", help="design tip speed ratio")
    s.add_argument("--hub-radius", type=float, default=0.0, metavar="M", help="m (default 0)")
    s.add_argument("--sections", type=int, default=20, metavar="N", help="default 20")
    s.add_argument("--airfoil", default="nominal", metavar="NAME|FILE")
    s.add_argument("--method", default="schmitz", choices=["betz", "schmitz",
                                                           "glauert-tiploss-drag"])
    s.add_argument("--cl", type=float, metavar="C", help="design lift coefficient (with --alpha; "
                   "default: the airfoil's maximum CL/CD)")
    s.add_argument("--alpha", type=float, metavar="DEG", help="design angle of attack, deg")
    s.add_argument("--max-chord", type=float, metavar="M", help="clip the chord (m)")
    s.add_argument("--format", choices=["table", "csv", "json"], help="print the design table "
                   "(default without -o: table)")
    s.add_argument("-o", "--output", metavar="rotor.toml", help="write the case file and "
                   "rotor_blade.csv beside it")
    s.add_argument("--force", action="store_true", help="overwrite existing files")
    s.set_defaults(func=cmd_design)

    s = sub.add_parser("optimize", help="optimise a blade's chord and twist for AEP or Cp "
                       "(SLSQP with exact gradients) and write it as a case file")
    s.add_argument("case", help="case file (TOML) or bundled case name (a station blade; "
                   "objective aep needs its [control] table)")
    s.add_argument("--objective", required=True, choices=["aep", "cp"], help="aep: annual "
                   "energy under the case's controller; cp: Cp at the case's operating point")
    s.add_argument("--mean-wind", type=float, metavar="V", help="annual mean wind speed, m/s "
                   "(objective aep; default: the case's [site] mean_wind_m_s)")
    s.add_argument("--weibull-k", type=float, metavar="K", help="Weibull shape (default: the "
                   "case's [site] weibull_k, else 2, Rayleigh)")
    s.add_argument("--max-chord", type=float, metavar="M", help="largest chord, m (default: the "
                   "case's largest)")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--max-thrust", type=float, metavar="N", help="largest thrust, N (aep: at "
                   "every wind speed of the power curve, so at rated)")
    g.add_argument("--thrust-ratio", type=float, metavar="F", help="largest thrust as a "
                   "fraction of the case's own (default 1: no higher than the baseline)")
    s.add_argument("--max-tip-speed", type=float, metavar="V", help="largest tip speed, m/s "
                   "(aep: caps the controller's max_rotor_speed_rpm)")
    s.add_argument("--control-points", type=int, default=6, metavar="N", help="control points "
                   "of chord and of twist along the span, 2..stations (default 6)")
    s.add_argument("--optimize-tsr", action="store_true", help="optimise the controller's "
                   "optimal TSR (aep) or the operating TSR (cp) too")
    s.add_argument("--max-iterations", type=int, default=100, metavar="N", help="SLSQP's "
                   "iterations at most (default 100)")
    s.add_argument("-o", "--output", required=True, metavar="optimized.toml", help="write the "
                   "case file, and its station table STEM_blade.csv beside it")
    s.add_argument("--force", action="store_true", help="overwrite existing files")
    s.set_defaults(func=cmd_optimize)

    s = sub.add_parser("workbook", help="write the live Excel workbook of a case")
    s.add_argument("case", nargs="?", help="case file or bundled name (default: Swift's Example 1 "
                   "plus the Beans VAWT sheet)")
    s.add_argument("-o", "--output", metavar="FILE", help="default: bem_sheet_example1.xlsx, or "
                   "the case name .xlsx")
    s.add_argument("--iteration", choices=["solver", "unrolled", "circular"], default="solver",
                   help="how the sheet iterates a (default: solver)")
    s.add_argument("--template", metavar="FILE", help="an instructor's .xlsx to fill a copy of")
    s.add_argument("--sweep-points", type=int, default=41, metavar="N",
                   help="points on the Cp-TSR sheet (default 41)")
    s.add_argument("--no-jacobian", action="store_true",
                   help="leave out the Jacobian sheet (dCP/d(chord, twist); docs/theory.md 10.1)")
    _add_model_flags(s)
    s.add_argument("--force", action="store_true", help="overwrite an existing file")
    s.set_defaults(func=cmd_workbook)

    s = sub.add_parser("vawt", help="Darrieus and H-rotors: Beans' closed form or the double-"
                       "multiple streamtube model, Cp against x")
    s.add_argument("case", nargs="?", help="VAWT case file or bundled name (default beans_base; "
                   "with --model dmst, sandia_5m)")
    s.add_argument("--model", choices=["beans", "dmst"], default="beans",
                   help="beans (closed form, default) or dmst (double-multiple streamtube)")
    s.add_argument("--detail", action="store_true", help="dmst: the per-streamtube table")
    s.add_argument("--x", metavar="START:STOP:STEP", help="tip speed ratios (default: 0 to past "
                   "cut-in)")
    s.add_argument("--azimuth", type=float, metavar="X", help="instead of the curve: C_N and Cp "
                   "against azimuth at tip speed ratio X")
    s.add_argument("--format", choices=["table", "csv", "json"], default="table")
    s.add_argument("-o", "--output", metavar="FILE")
    s.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    s.set_defaults(func=cmd_vawt, stdout_or_file=True)

    s = sub.add_parser("report", help="write comparison reports (HTML, PNG, CSV)")
    s.add_argument("names", nargs="*", metavar="NAME", help="report names, or all (default)")
    s.add_argument("-o", "--output", default="reports", metavar="DIR",
                   help="output folder (default: reports); each report in DIR/NAME/")
    s.add_argument("--list", action="store_true", help="list the reports")
    s.add_argument("--force", action="store_true", help="replace the files of report folders "
                   "that exist (without it an existing, non-empty DIR/NAME/ is refused)")
    s.set_defaults(func=cmd_report)

    s = sub.add_parser("assignment", help="per-student workbooks, answer keys and answers")
    s.add_argument("case", help="HAWT case file or bundled name")
    s.add_argument("--roster", required=True, metavar="ROSTER.csv",
                   help="student_id,name[,case keys such as operating.wind_speed_m_s]")
    s.add_argument("-o", "--output", required=True, metavar="DIR")
    s.add_argument("--vary", action="append", default=[], metavar="KEY=LOW:HIGH",
                   help="draw KEY from [LOW, HIGH] on the grid of the precision the sheet "
                   "shows, without replacement (no two students get the same set), for students "
                   "the roster leaves unset (repeatable)")
    s.add_argument("--seed", type=int, default=0, metavar="N")
    s.add_argument("--sheet", choices=["basic", "refined", "power", "design"], default="basic",
                   help="the sheet to hand out (power: the Power curve sheet's AEP cells, needs a "
                   "case with [control]; design: the Design sheet, needs a designed case)")
    s.add_argument("--force", action="store_true", help="write into a non-empty folder")
    s.set_defaults(func=cmd_assignment)

    s = sub.add_parser("grade", help="grade returned workbooks against their keys")
    s.add_argument("key_dir", metavar="KEY_DIR", help="the folder 'assignment' wrote")
    s.add_argument("submissions_dir", metavar="SUBMISSIONS_DIR")
    s.add_argument("-o", "--output", default="grades.xlsx", metavar="REPORT",
                   help="feedback workbook (default grades.xlsx; the summary also as .csv)")
    s.add_argument("--rtol", type=float, default=1e-3, help="relative tolerance (default 1e-3)")
    s.add_argument("--force", action="store_true", help="overwrite an existing report (.xlsx "
                   "and .csv)")
    s.set_defaults(func=cmd_grade)

    s = sub.add_parser("cases", help="list the bundled case templates")
    s.set_defaults(func=cmd_cases)

    for register in _EXTRA_COMMANDS:
        register(sub)
    for command in sub.choices.values():  # --quiet also after the command
        command.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                             help="print no warnings and no progress")
    return p


#: Functions that add further sub-commands (workbook, vawt, report, ...).
_EXTRA_COMMANDS: list[Callable[[Any], None]] = []


class Terminated(BaseException):
    """Raised by the SIGTERM handler so that every ``finally`` (temporary files) runs."""


def _on_sigterm(signum: int, frame: Any) -> None:
    raise Terminated()


#: Where to report a bug (printed with internal errors).
REPORT_HINT = ("this is a bug in bem_sheet, not a problem with your input: please report it "
               "with the command you ran and the files it read")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line. Exit status: 0 done, 2 bad input (one line on stderr),
    1 an internal error (a bug; one line and a hint to report it), 130/143 interrupted."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error (one line printed)
        return exc.code if isinstance(exc.code, int) else 2
    progress.set_quiet(args.quiet)
    previous = None
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread: leave signals alone
        previous = None
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            args.caught = caught  # the commands list these in their JSON "warnings"
            _check_output(args)
            try:
                code = args.func(args)
            finally:
                progress.close_all()  # an error message starts on a line of its own
        _print_warnings(args, _warnings_of(args))  # any not printed with the output
        return code
    except InternalError as exc:
        print(f"{PROG}: internal error: {_one_line(exc)}; {REPORT_HINT}", file=sys.stderr)
        return 1
    except BemSheetError as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print(f"{PROG}: terminated", file=sys.stderr)
        return 143
    except BrokenPipeError:
        return 0
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{PROG}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: say so briefly, never a traceback
        print(f"{PROG}: internal error: {type(exc).__name__}: {_one_line(exc)}; {REPORT_HINT}",
              file=sys.stderr)
        return 1
    finally:
        progress.set_quiet(False)
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _one_line(exc: BaseException, limit: int = 600) -> str:
    text = " ".join(str(exc).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
