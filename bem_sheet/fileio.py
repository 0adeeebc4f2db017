"""Atomic file output: write to a temporary file beside the target, then rename.

A failure part-way never leaves a half-written file, nor clobbers the old one.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import InputError


def is_special(path: Path) -> bool:
    """True for an existing non-regular file (a device such as /dev/null, a pipe, a socket)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def check_writable(path: Path, *, force: bool = True) -> None:
    """Raise a clear error if ``path`` cannot be written (or exists and not ``force``)."""
    if is_special(path):
        return
    if path.exists() and not force:
        raise InputError("file exists; pass --force to overwrite it", source=path)
    if path.is_dir():
        raise InputError("is a folder, not a file", source=path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError("the folder does not exist", source=parent)
    if not os.access(parent, os.W_OK):
        raise InputError("the folder is not writable", source=parent)


@contextlib.contextmanager
def atomic_path(path: str | Path, *, force: bool = True) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it over ``path`` on success."""
    path = Path(path)
    check_writable(path, force=force)
    if is_special(path):
        # a device or pipe (/dev/stdout, /dev/null): write straight to it, never replace it
        yield path
        return
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        if not force and path.exists():
            raise InputError("file exists; pass --force to overwrite it", source=path)
        os.chmod(tmp_path, 0o644)
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def atomic_write_text(path: str | Path, text: str, *, force: bool = True) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path, force=force) as tmp:
        tmp.write_text(text, encoding="utf-8")
