"""The ``report`` command: the comparison reports as HTML, PNG and CSV."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from .. import progress
from ..errors import InputError
from .output import PROG


def cmd_report(args: argparse.Namespace) -> int:
    """Build and write the named comparison reports (all by default) into -o DIR.
    Returns the exit status (0)."""
    from ..report import REPORTS, write_reports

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


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``report`` command to ``sub``."""
    s = sub.add_parser("report", help="write comparison reports (HTML, PNG, CSV)")
    s.add_argument("names", nargs="*", metavar="NAME", help="report names, or all (default)")
    s.add_argument("-o", "--output", default="reports", metavar="DIR",
                   help="output folder (default: reports); each report in DIR/NAME/")
    s.add_argument("--list", action="store_true", help="list the reports")
    s.add_argument("--force", action="store_true", help="replace the files of report folders "
                   "that exist (without it an existing, non-empty DIR/NAME/ is refused)")

    return s
