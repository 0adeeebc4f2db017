"""The ``cases`` command: the bundled case templates."""

from __future__ import annotations

import argparse
from typing import Any


def cmd_cases(args: argparse.Namespace) -> int:
    """Print the bundled case templates: name, kind (hawt or vawt) and title.
    Returns the exit status (0)."""
    import tomllib

    from ..resources import templates_dir

    rows = []
    for path in sorted(templates_dir().glob("*.toml")):  # the package's own files, read directly
        data = tomllib.loads(path.read_text(encoding="utf-8"))
        kind = "vawt" if "vawt" in data else "hawt"
        rows.append((path.stem, kind, str(data.get("title", ""))))
    width = max(len(r[0]) for r in rows)
    for name, kind, title in rows:
        print(f"{name:<{width}}  {kind}  {title}")
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``cases`` command to ``sub``."""
    s = sub.add_parser("cases", help="list the bundled case templates")
    return s
