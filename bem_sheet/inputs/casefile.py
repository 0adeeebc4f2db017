"""Case files (TOML): where a case file is (a path or a bundled template's name), its one
parse, and the checks of its tables' structure that every case reader shares (HAWT and
VAWT). The checks of single values (a number in a range, a switch) are
:mod:`bem_sheet.model.values`.

Each check raises :class:`~bem_sheet.errors.InputError` naming the file, the key,
the value and what is allowed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import InputError
from ..resources import templates_dir
from .fileio import read_text
from .limits import load_toml

# --------------------------------------------------------------------------- files


def bundled_cases() -> list[Path]:
    """The case templates shipped with bem_sheet."""
    return sorted(templates_dir().glob("*.toml"))


def resolve_case_path(spec: str | Path) -> Path:
    """A case path as given, or the name of a bundled template (with or without .toml)."""
    p = Path(spec)
    if p.is_file():
        return p
    for candidate in (templates_dir() / p, templates_dir() / f"{spec}.toml"):
        if candidate.is_file():
            return candidate
    names = ", ".join(c.stem for c in bundled_cases())
    raise InputError(f"no such case file or bundled case (bundled: {names})", value=str(spec))


def bundled_case_summaries() -> list[tuple[str, str, str]]:
    """The bundled case templates as ``(name, kind, title)``: kind ``"vawt"`` for a file with
    a ``[vawt]`` table, else ``"hawt"``; the title ``""`` when the file gives none.

    Each file is parsed by :func:`read_toml` (the size, nesting and number caps of every case
    read), so a malformed or oversized template is an
    :class:`~bem_sheet.errors.InputError` naming it.
    """
    rows = []
    for path in bundled_cases():
        data = read_toml(path)
        rows.append((path.stem, "vawt" if "vawt" in data else "hawt", str(data.get("title", ""))))
    return rows


def read_toml(path: Path) -> dict[str, Any]:
    """Parse a TOML case file: UTF-8, with or without a byte-order mark, once, within the
    nesting and number caps of :mod:`bem_sheet.inputs.limits`."""
    return load_toml(read_text(path, "the case file"), path)


def table(data: dict[str, Any], name: str, src: str, required: bool = True) -> dict[str, Any]:
    """The table ``[name]`` of parsed case ``data`` (``{}`` when absent and not required)."""
    if name not in data:
        if required:
            raise InputError(f"missing table [{name}]", source=src, key=name)
        return {}
    t = data[name]
    if not isinstance(t, dict):
        raise InputError(f"must be a table [{name}]", source=src, key=name, value=t)
    return t


def required(t: dict[str, Any], key: str, src: str, table: str) -> Any:
    """``t[key]``, or an InputError naming ``table.key`` when it is missing."""
    if key not in t:
        raise InputError("missing key", source=src, key=f"{table}.{key}")
    return t[key]


def only_keys(t: dict[str, Any], allowed: tuple[str, ...], src: str, table: str) -> None:
    """An InputError for the first key of ``t`` not in ``allowed``."""
    for key in t:
        if key not in allowed:
            full = f"{table}.{key}" if table else key
            raise InputError(f"unknown key; allowed here: {', '.join(allowed)}", source=src,
                             key=full, show_value=False)


__all__ = ["bundled_case_summaries", "bundled_cases", "only_keys", "read_toml", "required",
           "resolve_case_path", "table"]
