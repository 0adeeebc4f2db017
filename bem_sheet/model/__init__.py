"""The model layer: what a case is (its dataclasses), the airfoil tables, the blade's
coordinates, the names of the models a case may choose, the ranges of its values, and
physical constants. It imports nothing of bem_sheet but the base (:mod:`bem_sheet.errors`)
and :mod:`bem_sheet.numerics` (docs/architecture.md)."""
