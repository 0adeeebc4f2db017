"""Second derivatives by dual numbers over dual numbers (docs/theory.md section 10.2).

A :class:`Jet` is ``a + b eps`` with ``eps^2 = 0``, where ``a`` and ``b`` are
:class:`~bem_sheet.numerics.dual.Dual` numbers over the same K inner seeds. Through numpy's ufuncs
the outer part ``b`` carries the derivative along one outer direction, and the inner
derivatives of ``b`` are the mixed second derivatives along (outer direction, inner seed k):

    f(x + t eps) = f(x) + (grad f . t) eps,     d/dx_k (grad f . t) = (Hess f . t)_k   (10.24)

The chain rule is the one of :mod:`bem_sheet.numerics.dual`: each ufunc's partials (``dual.DERIVATIVE_RULES``)
are evaluated on the inner duals, so they carry their own derivatives, and the outer part is
their product with the inputs' outer parts. Kinks are as in :mod:`bem_sheet.numerics.dual`
(``minimum``/``maximum`` follow the argument chosen; ``floor`` has derivative 0).

A Jet is a subclass of Dual only so that numpy dispatches a ufunc with both kinds of inputs to
:meth:`Jet.__array_ufunc__` first, and so that the kernel's functions (which test
``isinstance(x, Dual)`` to keep dual numbers as they are) keep it; it stores no value of its own.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .dual import BOOLEAN_UFUNCS, DERIVATIVE_RULES, Dual
from .dual import where as _dual_where


class Jet(Dual):
    """``a + b eps``: ``a`` the inner dual (value and first derivatives along the inner seeds),
    ``b`` the outer derivative (a dual over the same seeds, or None for zero)."""

    __slots__ = ("a", "b")
    #: Read by numerics.dual.where, which hands a jet to :meth:`select`.
    second_order = True

    def __init__(self, a: Dual, b: Dual | None = None) -> None:  # noqa: D107 (no Dual init)
        self.a = a
        self.b = b

    # the value and the first derivatives are the inner dual's
    @property
    def v(self) -> np.ndarray:  # type: ignore[override]
        return self.a.v

    @property
    def d(self) -> np.ndarray:
        return self.a.d

    @property
    def shape(self) -> tuple[int, ...]:
        return self.a.shape

    @property
    def ndim(self) -> int:
        return self.a.ndim

    @property
    def size(self) -> int:
        return self.a.size

    def __len__(self) -> int:
        return len(self.a)

    @property
    def outer(self) -> Dual:
        """The outer part as a dual (zeros where it is None)."""
        if self.b is not None:
            return self.b
        return Dual.const(np.zeros(self.a.shape), self.a.seeds)

    def __repr__(self) -> str:
        return f"Jet({self.a!r}, {self.b!r})"

    def __getitem__(self, key: Any) -> Jet:
        return Jet(self.a[key], None if self.b is None else self.b[key])

    def __setitem__(self, key: Any, val: Any) -> None:
        a = Dual(self.a.v, self.a.dd, self.a.idx, self.a.seeds)  # copy on write
        a[key] = val.a if isinstance(val, Jet) else val
        self.a = a
        vb = val.b if isinstance(val, Jet) else None
        if vb is None and self.b is None:
            return
        b = self.outer
        b = Dual(b.v, b.dd, b.idx, b.seeds)
        b[key] = vb if vb is not None else 0.0
        self.b = b

    def reshape(self, *shape: Any) -> Jet:
        return Jet(self.a.reshape(*shape), None if self.b is None else self.b.reshape(*shape))

    def sum(self, axis: int | None = None) -> Jet:
        return Jet(self.a.sum(axis), None if self.b is None else self.b.sum(axis))

    def __array_ufunc__(self, ufunc: np.ufunc, method: str, *inputs: Any, **kwargs: Any) -> Any:
        if method != "__call__" or kwargs.get("out") is not None:
            raise TypeError(f"Jet does not support {ufunc.__name__}.{method} or out=")
        name = ufunc.__name__
        inner = [x.a if isinstance(x, Jet) else x for x in inputs]
        if name in BOOLEAN_UFUNCS:
            return ufunc(*[x.v if isinstance(x, Dual) else x for x in inner])
        out = ufunc(*inner)
        if not isinstance(out, Dual):
            k = next(x.a.seeds for x in inputs if isinstance(x, Jet))
            out = Dual.const(out, k)
        need = tuple(isinstance(x, Jet) and x.b is not None for x in inputs)
        if not any(need):
            return Jet(out)
        if name in ("minimum", "maximum", "fmin", "fmax"):
            va, vb = (x.v if isinstance(x, Dual) else np.asarray(x) for x in inner)
            pick = (out.v == va) | np.isnan(vb)
            partials: tuple[Any, ...] = (np.where(pick, 1.0, 0.0), np.where(pick, 0.0, 1.0))
        elif name == "power":
            base, expo = inner
            partials = (expo * np.power(base, expo - 1.0) if need[0] else None,
                        out * np.log(base) if need[1] else None)
        else:
            partials = DERIVATIVE_RULES[name](need, out, *inner)
        b = None
        for x, p, nx in zip(inputs, partials, need, strict=True):
            if not nx or p is None:
                continue
            term = x.b if isinstance(p, str) else x.b * p
            b = term if b is None else b + term
        return Jet(out, b)

    @staticmethod
    def select(cond: Any, x: Any, y: Any) -> Jet:
        """np.where on jets (:func:`where`), as numerics.dual.where calls it."""
        return where(cond, x, y)

    def __array_function__(self, func: Any, types: Any, args: Any, kwargs: Any) -> Any:
        if func is np.where:
            return where(*args, **kwargs)
        if func in (np.any, np.all, np.isfinite, np.shape, np.ndim, np.size):
            return func(*[x.v if isinstance(x, Dual) else x for x in args], **kwargs)
        raise TypeError(f"Jet does not support {func.__name__}")


def where(cond: Any, x: Any, y: Any) -> Jet:
    """np.where for jets: the value, derivatives and outer part of the branch chosen."""
    xa = x.a if isinstance(x, Jet) else x
    ya = y.a if isinstance(y, Jet) else y
    a = _dual_where(cond, xa, ya)
    if not isinstance(a, Dual):
        k = next(z.a.seeds for z in (x, y) if isinstance(z, Jet))
        a = Dual.const(a, k)
    xb = x.b if isinstance(x, Jet) else None
    yb = y.b if isinstance(y, Jet) else None
    if xb is None and yb is None:
        return Jet(a)
    b = _dual_where(cond, 0.0 if xb is None else xb, 0.0 if yb is None else yb)
    return Jet(a, b)


def seed(v: Any, k: int, seeds: int, outer: Any = None, pattern: Any = 1.0) -> Jet:
    """``v`` as inner seed k of ``seeds`` (d v / d x_k = ``pattern``) with outer derivative
    ``outer`` (an array of v's shape, a number, or None for zero)."""
    a = Dual.seed(v, k, seeds, pattern)
    if outer is None:
        return Jet(a)
    return Jet(a, Dual.const(np.broadcast_to(np.asarray(outer, float), a.shape).copy(), seeds))
