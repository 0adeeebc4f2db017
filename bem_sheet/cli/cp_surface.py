"""The ``cp-surface`` command: Cp, Ct and Cq against TSR and pitch (a ROSCO file or CSV)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .. import progress
from ..inputs.fileio import frame_to_csv
from .flags import pitch_range, tsr_range
from .output import PROG, emit, print_warnings, warnings_of
from .ranges import check_grid


def cmd_cp_surface(args: argparse.Namespace) -> int:
    """Write Cp, Ct and Cq against TSR and pitch: a ROSCO performance file (.txt) or CSV.
    Returns the exit status (0)."""
    from ..hawt.surfaces import cp_surface
    from ..inputs.case import load_case
    from ..inputs.rosco import write_rosco

    tsr = tsr_range(args.tsr)
    pitch = pitch_range(args.pitch)
    check_grid(tsr.size * pitch.size, "--tsr x --pitch")
    case = load_case(args.case)
    surface = cp_surface(case, tsr=tsr, pitch_deg=pitch,
                         progress=progress.callback("Cp surface", unit="points"))
    print_warnings(args, warnings_of(args, surface.attrs.get("warnings", [])))
    out = args.output
    if out is None:
        text = frame_to_csv(surface)
        emit(text, None)
    elif Path(out).suffix.lower() == ".csv":
        emit(frame_to_csv(surface), out, args.force)
    else:
        write_rosco(surface, out, title=case.title or "bem_sheet", force=args.force)
        print(f"{PROG}: wrote {out}", file=sys.stderr)
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``cp-surface`` command to ``sub``."""
    s = sub.add_parser("cp-surface", help="Cp, Ct, Cq against TSR and pitch (ROSCO Cp_Ct_Cq.txt "
                       "or CSV)")
    s.add_argument("case", help="case file (TOML) or bundled case name")
    s.add_argument("--tsr", required=True, metavar="A:B:S")
    s.add_argument("--pitch", required=True, metavar="A:B:S", help="deg (write --pitch=-5:10:1 "
                   "for a negative start)")
    s.add_argument("-o", "--output", metavar="FILE.txt|FILE.csv", help="a ROSCO performance file "
                   "(.txt) or CSV (default: CSV on stdout)")
    s.add_argument("--force", action="store_true", help="overwrite an existing -o file")
    s.set_defaults(stdout_or_file=True)

    return s
