"""The model layer: what a case is (its dataclasses), the airfoil tables, the names of the
models a case may choose, and physical constants. It imports nothing of bem_sheet but
:mod:`bem_sheet.errors` (docs/architecture.md)."""
