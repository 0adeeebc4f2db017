"""What a command prints: JSON and tables, its output on stdout or in an -o file, its
warnings on stderr, and the checks of an -o name before any work."""

from __future__ import annotations

import argparse
import json
import re
import sys
import unicodedata
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import progress
from ..errors import InputError
from ..inputs.fileio import atomic_write_text, check_writable, write_error
from .ranges import PROGRESS_MIN_POINTS

PROG = "bem-sheet"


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


def show_value(v: Any) -> str:
    """A table's value as text: booleans and integers as such, floats to 6 significant digits."""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return f"{v:.6g}"
    return str(v)


def emit(text: str, output: str | None, force: bool = False) -> None:
    """Write ``text`` to the file ``output`` (atomically; ``force`` replaces one that exists)
    and say so on stderr, or, without ``output``, to stdout."""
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


#: The bem_sheet package folder: warnings name their place relative to it.
_PACKAGE_DIR = Path(__file__).resolve().parent.parent
_FP_WARNING = re.compile(r"(overflow|underflow|divide by zero|invalid value) encountered in")


def warning_text(w: warnings.WarningMessage) -> str:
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


def warnings_of(args: argparse.Namespace, own: Sequence[str] = ()) -> list[str]:
    """The command's own warnings, then every warning caught so far, each once: what is
    printed on stderr and what JSON outputs list under ``warnings``."""
    out: list[str] = []
    for text in [*own, *(warning_text(w) for w in getattr(args, "caught", None) or [])]:
        text = " ".join(str(text).split())
        if text not in out:
            out.append(text)
    return out


def print_warnings(args: argparse.Namespace, texts: Sequence[str]) -> None:
    """Print the warnings not yet printed on stderr (none with --quiet)."""
    printed = args.__dict__.setdefault("printed_warnings", set())
    for text in texts:
        if text in printed:
            continue
        printed.add(text)
        if not getattr(args, "quiet", False):
            print(f"{PROG}: warning: {text}", file=sys.stderr)


def finish_output(text: str, args: argparse.Namespace, warnings_: Sequence[str] = ()) -> int:
    """Print the command's warnings on stderr, then its output (to -o FILE or stdout)."""
    print_warnings(args, warnings_of(args, warnings_))
    emit(text, args.output, args.force)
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


def check_output(args: argparse.Namespace) -> None:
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


def progress_bar(total: int, label: str = "solving") -> Callable[[int, int], None] | None:
    """A progress(done, total) callback for the solver APIs when the work is long enough
    (``total`` element solves or points) and stderr is a terminal, else None."""
    if total < PROGRESS_MIN_POINTS:
        return None
    return progress.callback(label, unit="points")


