"""Moved to :mod:`bem_sheet.numerics.jet` (kept for importers the lead rewrites at merge)."""

from ..numerics.jet import Jet, seed, where

__all__ = ["Jet", "seed", "where"]
