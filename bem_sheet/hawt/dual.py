"""Moved to :mod:`bem_sheet.numerics.dual` (kept for importers the lead rewrites at merge)."""

from ..numerics.dual import Dual, concatenate, cumsum, value, where

__all__ = ["Dual", "concatenate", "cumsum", "value", "where"]
