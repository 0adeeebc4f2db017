"""The ``cases`` command: the bundled case templates."""

from __future__ import annotations

import argparse
from typing import Any


def cmd_cases(args: argparse.Namespace) -> int:
    """Print the bundled case templates: name, kind (hawt or vawt) and title.
    Returns the exit status (0); a malformed template is an InputError (exit 2)."""
    from ..inputs.casefile import bundled_case_summaries

    rows = bundled_case_summaries()
    width = max((len(r[0]) for r in rows), default=0)
    for name, kind, title in rows:
        print(f"{name:<{width}}  {kind}  {title}")
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``cases`` command to ``sub``."""
    s = sub.add_parser("cases", help="list the bundled case templates")
    return s
