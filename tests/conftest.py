from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"


@pytest.fixture
def shared() -> Path:
    if not SHARED.is_dir():
        pytest.skip("../shared reference data not present")
    return SHARED


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path
