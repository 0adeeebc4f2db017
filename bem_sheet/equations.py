"""How an equation carries its spreadsheet formula: the one registry every layer's equations
use (the base layer: it imports nothing of bem_sheet).

A numeric function (on numpy arrays, and on the forward-mode numbers of
:mod:`bem_sheet.numerics.dual` where it is written with numpy's ufuncs) is given, by the
decorator :func:`equation_registry` makes, its spreadsheet formula (``fn.formula``: the
cells' references, Excel text, -> the cell's formula) and its place in docs/theory.md
(``fn.equation``), and is listed by name in its module's table
(:data:`bem_sheet.hawt.element.EQUATIONS`, :data:`bem_sheet.model.airfoil.AIRFOIL_EQUATIONS`,
:data:`bem_sheet.model.reynolds_polars.LOOKUP_EQUATIONS`, ...). The engine calls the
function, the workbook writes its formula, and the tests evaluate one against the other.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any


def equation_registry(table: dict[str, Callable[..., Any]]
                      ) -> Callable[[Callable[..., str], str],
                                    Callable[[Callable[..., Any]], Callable[..., Any]]]:
    """A decorator factory registering numeric functions in ``table``: ``@reg(formula,
    equation)`` gives the function its spreadsheet formula (``formula``: the cells'
    references, Excel text, -> the cell's formula) and its place in docs/theory.md
    (``equation``), and lists it in ``table`` by name."""

    def equation(formula: Callable[..., str], where: str
                 ) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
        def register(fn: Callable[..., Any]) -> Callable[..., Any]:
            fn.formula = formula  # type: ignore[attr-defined]
            fn.equation = where  # type: ignore[attr-defined]
            table[fn.__name__] = fn
            return fn

        return register

    return equation


__all__ = ["equation_registry"]
