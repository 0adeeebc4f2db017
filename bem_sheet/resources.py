"""Where the bundled airfoil tables and case templates live.

In an installed wheel they are inside the package (``bem_sheet/airfoils``,
``bem_sheet/templates``, put there by the build); in a source checkout they are the
top-level ``airfoils/`` and ``templates/`` folders of the repository.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _data_dir(name: str) -> Path:
    for candidate in (_PACKAGE / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"bem_sheet's bundled '{name}' folder is missing: looked in {_PACKAGE / name} "
        f"and {_PACKAGE.parent / name}; reinstall the package"
    )


def airfoils_dir() -> Path:
    """Folder of the bundled airfoil tables."""
    return _data_dir("airfoils")


def templates_dir() -> Path:
    """Folder of the bundled case templates."""
    return _data_dir("templates")
