"""The ``design`` command: the ideal blade (Betz, Schmitz, Glauert with tip loss and drag)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from ..inputs.fileio import check_writable, frame_to_csv
from .output import PROG, emit, print_warnings, to_json, warnings_of


def cmd_design(args: argparse.Namespace) -> int:
    """Design the ideal blade; write it as a case file (-o) and/or print its table.
    Returns the exit status (0)."""
    from ..api import design_rotor
    from ..inputs.case_writer import write_design_case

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
    texts = warnings_of(args)
    print_warnings(args, texts)
    if args.format == "json":
        emit(to_json({"method": d.method, "design_tsr": d.design_tsr,
                       "cl_design": d.cl_design, "alpha_design_deg": d.alpha_design_deg,
                       "stations": d.table.to_dict(orient="records"), "warnings": texts}), None)
    elif args.format == "csv":
        emit(frame_to_csv(d.table), None)
    elif args.format == "table":
        emit(f"{d.case.title}; design C_L {d.cl_design:.6g} at alpha "
              f"{d.alpha_design_deg:.6g} deg\n" + d.table.to_string(
                  index=False, float_format=lambda x: f"{x:.6g}") + "\n", None)
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``design`` command to ``sub``."""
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

    return s
