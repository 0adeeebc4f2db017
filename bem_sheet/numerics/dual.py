"""Forward-mode dual numbers on numpy arrays (docs/theory.md section 10).

A :class:`Dual` carries a value array ``v`` and the derivatives ``d`` of that value along
K seed directions, ``d.shape == (K,) + v.shape``: d[k] = dv/dx_k. numpy's ufuncs
(``np.sin(x)``, ``x * y``, ``np.arctan2(y, x)``, ...) dispatch to :meth:`Dual.__array_ufunc__`,
which applies the chain rule (eq. 10.2) elementwise, so the element equations
(``bem_sheet.hawt.element``: ``local_solidity``, ``prandtl_factor``, ``load_parameter``,
``buhl_induction``, ...) evaluate their derivatives unchanged. Comparisons act on
the values and return plain boolean arrays; ``np.where``, ``np.any`` and ``np.all`` are
supported through ``__array_function__``. Derivatives at a kink are one-sided: ``abs``
at 0 gives 0, ``minimum``/``maximum``/``fmin``/``fmax`` follow the argument that is chosen
(the first on a tie), ``floor`` has derivative 0.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def _lift(d: np.ndarray, ndim: int) -> np.ndarray:
    """``d`` (K, *shape) with axes inserted after K so that its value part has ``ndim``
    dimensions (right-aligned broadcasting then pairs it with value-shaped arrays)."""
    extra = ndim - (d.ndim - 1)
    if extra <= 0:
        return d
    return d.reshape((d.shape[0],) + (1,) * extra + d.shape[1:])


def value(x: Any) -> Any:
    """The value part of a dual (or ``x`` itself)."""
    return x.v if isinstance(x, Dual) else x


class Dual:
    """A value array and its derivatives along K seed directions.

    Only the seeds a value depends on are stored (``idx``, sorted seed numbers, and
    ``dd[i]`` the derivative along seed ``idx[i]``): the inflow angle's sine depends on one
    seed, the residual on all, and the cost of each operation follows. :attr:`d` is the
    dense (K, *shape) array.
    """

    __slots__ = ("v", "dd", "idx", "seeds")
    __array_priority__ = 1000.0

    def __init__(self, v: Any, d: np.ndarray, idx: tuple[int, ...] | None = None,
                 seeds: int | None = None) -> None:
        self.v = np.asarray(v, dtype=float)
        self.dd = np.asarray(d, dtype=float)
        if idx is None:
            idx = tuple(range(self.dd.shape[0]))
            seeds = self.dd.shape[0]
        self.idx = idx
        self.seeds = int(seeds if seeds is not None else (max(idx) + 1 if idx else 0))

    @classmethod
    def seed(cls, v: Any, k: int, seeds: int, pattern: Any = 1.0) -> Dual:
        """``v`` as the k-th of ``seeds`` directions (d v / d x_k = ``pattern``)."""
        v = np.asarray(v, dtype=float)
        d = np.empty((1,) + v.shape)
        d[0] = pattern
        return cls(v, d, (k,), seeds)

    @classmethod
    def const(cls, v: Any, seeds: int) -> Dual:
        v = np.asarray(v, dtype=float)
        return cls(v, np.zeros((0,) + v.shape), (), seeds)

    @property
    def d(self) -> np.ndarray:
        """The derivatives along every seed, (K, *shape)."""
        out = np.zeros((self.seeds,) + self.v.shape)
        if self.idx:
            out[list(self.idx)] = np.broadcast_to(self.dd, (len(self.idx),) + self.v.shape)
        return out

    def _on(self, idx: tuple[int, ...]) -> np.ndarray:
        """The stored derivatives spread onto the seeds ``idx`` (a superset of self.idx)."""
        if idx == self.idx:
            return self.dd
        out = np.zeros((len(idx),) + self.dd.shape[1:])
        if self.idx:
            out[_rows(idx, self.idx)] = self.dd
        return out

    # ------------------------------------------------------------------ array-like
    @property
    def shape(self) -> tuple[int, ...]:
        return self.v.shape

    @property
    def ndim(self) -> int:
        return self.v.ndim

    @property
    def size(self) -> int:
        return self.v.size

    def __len__(self) -> int:
        return len(self.v)

    def dense_derivatives(self) -> np.ndarray:
        """The derivatives along every seed this number carries, one row per seed of
        ``idx``, broadcast to the value's shape (a read-only view)."""
        return np.broadcast_to(self.dd, (len(self.idx),) + self.v.shape)


    def __getitem__(self, key: Any) -> Dual:
        key_t = key if isinstance(key, tuple) else (key,)
        return Dual(self.v[key], self.dense_derivatives()[(slice(None),) + key_t], self.idx, self.seeds)

    def __setitem__(self, key: Any, val: Any) -> None:
        key_t = key if isinstance(key, tuple) else (key,)
        idx = _union(self.idx, val.idx) if isinstance(val, Dual) else self.idx
        self.v = self.v.copy()  # copy on write: a ufunc's result may share its input's arrays
        self.dd = np.array(np.broadcast_to(self._on(idx), (len(idx),) + self.v.shape))
        self.idx = idx
        self.v[key] = value(val)
        if isinstance(val, Dual):
            self.dd[(slice(None),) + key_t] = val._on(idx)
        else:
            self.dd[(slice(None),) + key_t] = 0.0

    def reshape(self, *shape: Any) -> Dual:
        shape = shape[0] if len(shape) == 1 and isinstance(shape[0], tuple) else shape
        v = self.v.reshape(shape)
        return Dual(v, self.dense_derivatives().reshape((len(self.idx),) + v.shape), self.idx, self.seeds)

    def sum(self, axis: int | None = None) -> Dual:
        dd = self.dense_derivatives()
        if axis is None:
            return Dual(self.v.sum(), dd.reshape(len(self.idx), -1).sum(axis=1), self.idx,
                        self.seeds)
        ax = axis if axis >= 0 else self.ndim + axis
        return Dual(self.v.sum(axis=ax), dd.sum(axis=ax + 1), self.idx, self.seeds)

    def __repr__(self) -> str:
        return f"Dual({self.v!r}, seeds={self.idx} of {self.seeds})"

    # ------------------------------------------------------------------ operators
    def __add__(self, o): return np.add(self, o)
    def __radd__(self, o): return np.add(o, self)
    def __sub__(self, o): return np.subtract(self, o)
    def __rsub__(self, o): return np.subtract(o, self)
    def __mul__(self, o): return np.multiply(self, o)
    def __rmul__(self, o): return np.multiply(o, self)
    def __truediv__(self, o): return np.true_divide(self, o)
    def __rtruediv__(self, o): return np.true_divide(o, self)
    def __pow__(self, o): return np.power(self, o)
    def __rpow__(self, o): return np.power(o, self)
    def __neg__(self): return np.negative(self)
    def __pos__(self): return self
    def __abs__(self): return np.absolute(self)
    def __lt__(self, o): return self.v < value(o)
    def __le__(self, o): return self.v <= value(o)
    def __gt__(self, o): return self.v > value(o)
    def __ge__(self, o): return self.v >= value(o)

    # ------------------------------------------------------------------ numpy protocol
    def __array_ufunc__(self, ufunc: np.ufunc, method: str, *inputs: Any, **kwargs: Any) -> Any:
        if method != "__call__" or kwargs.get("out") is not None:
            raise TypeError(f"Dual does not support {ufunc.__name__}.{method} or out=")
        vals = [value(x) for x in inputs]
        name = ufunc.__name__
        if name in BOOLEAN_UFUNCS:
            return ufunc(*vals, **kwargs)
        duals = [x for x in inputs if isinstance(x, Dual)]
        idx = duals[0].idx
        for x in duals[1:]:
            if x.idx != idx:
                idx = _union(idx, x.idx)
        need = tuple(isinstance(x, Dual) and bool(x.idx) for x in inputs)
        # the caller holds np.errstate where a branch not taken may divide by zero
        out = ufunc(*vals)
        partials = DERIVATIVE_RULES[name](need, out, *vals) if any(need) else (None,) * len(inputs)
        nd = np.ndim(out)
        shape = (len(idx),) + np.shape(out)
        d = None
        own = False  # d is this call's own array (safe to add into)
        later = []
        for x, p, nx in zip(inputs, partials, need, strict=True):
            if not nx or p is None:
                continue
            if x.idx != idx:  # on fewer seeds: added row by row below
                later.append((x, p))
                continue
            dx = _lift(x.dd, nd)
            term = dx if isinstance(p, str) else dx * p
            if d is None:
                d, own = term, term is not dx
            else:
                d, own = d + term, True
        for x, p in later:
            if d is None or not own or d.shape != shape:
                d = np.zeros(shape) if d is None else np.array(np.broadcast_to(d, shape))
                own = True
            dx = _lift(x.dd, nd)
            for j, row in enumerate(_positions(idx, x.idx)):  # contiguous rows, in place
                d[row] += dx[j] if isinstance(p, str) else dx[j] * p
        k = duals[0].seeds
        if d is None:
            return Dual(out, np.zeros((0,) + np.shape(out)), (), k)
        if d.shape != shape:
            d = np.broadcast_to(d, shape)
        return Dual(out, d, idx, k)

    def __array_function__(self, func: Any, types: Any, args: Any, kwargs: Any) -> Any:
        if func is np.where:
            return where(*args, **kwargs)
        if func in (np.any, np.all, np.isfinite, np.shape, np.ndim, np.size):
            return func(*[value(a) for a in args], **kwargs)
        if func is np.concatenate:
            return concatenate(*args, **kwargs)
        raise TypeError(f"Dual does not support {func.__name__}")


def _union(a: tuple[int, ...], b: tuple[int, ...]) -> tuple[int, ...]:
    return a if a == b else tuple(sorted(set(a) | set(b)))


_ROWS: dict[tuple[tuple[int, ...], tuple[int, ...]], Any] = {}
_POS: dict[tuple[tuple[int, ...], tuple[int, ...]], list[int]] = {}


def _positions(idx: tuple[int, ...], sub: tuple[int, ...]) -> list[int]:
    """The row of each seed of ``sub`` among ``idx``."""
    key = (idx, sub)
    r = _POS.get(key)
    if r is None:
        r = [idx.index(k) for k in sub]
        if len(_POS) < 4096:
            _POS[key] = r
    return r


def _rows(idx: tuple[int, ...], sub: tuple[int, ...]) -> Any:
    """The rows of the seeds ``sub`` among ``idx`` (a slice where they are contiguous)."""
    key = (idx, sub)
    r = _ROWS.get(key)
    if r is None:
        pos = [idx.index(k) for k in sub]
        r = slice(pos[0], pos[-1] + 1) if pos == list(range(pos[0], pos[-1] + 1)) else pos
        if len(_ROWS) < 4096:
            _ROWS[key] = r
    return r


def where(cond: Any, x: Any, y: Any) -> Dual | np.ndarray:
    """np.where for duals: the value and the derivative of the branch chosen."""
    for z in (x, y):  # a jet (jet.py, second order) chooses for itself
        if getattr(z, "second_order", False):
            return z.select(cond, x, y)
    cond = np.asarray(cond, dtype=bool)
    v = np.where(cond, value(x), value(y))
    if not isinstance(x, Dual) and not isinstance(y, Dual):
        return v
    k = x.seeds if isinstance(x, Dual) else y.seeds
    idx = _union(x.idx if isinstance(x, Dual) else (), y.idx if isinstance(y, Dual) else ())
    nd = v.ndim
    dx = _lift(x._on(idx), nd) if isinstance(x, Dual) else 0.0
    dy = _lift(y._on(idx), nd) if isinstance(y, Dual) else 0.0
    d = np.where(cond, dx, dy)
    return Dual(v, np.broadcast_to(d, (len(idx),) + v.shape), idx, k)


def concatenate(parts: Any, axis: int = 0) -> Any:
    """np.concatenate of duals, plain arrays and scalars along ``axis`` (of the values): a
    dual where any part is one, else numpy's own concatenation (the same numbers bit for
    bit). A scalar or 0-d part (a float, a 0-d dual) enters as one entry (1-D parts)."""
    ps = [p if isinstance(p, Dual) or np.ndim(p) else np.reshape(p, 1) for p in parts]
    ps = [p.reshape(1) if isinstance(p, Dual) and p.ndim == 0 else p for p in ps]
    duals = [p for p in ps if isinstance(p, Dual)]
    if not duals:
        return np.concatenate([np.asarray(p, dtype=float) for p in ps], axis=axis)
    k = duals[0].seeds
    ps = [p if isinstance(p, Dual) else Dual.const(p, k) for p in ps]
    idx: tuple[int, ...] = ()
    for p in ps:
        idx = _union(idx, p.idx)
    ax = axis if axis >= 0 else ps[0].ndim + axis
    dd = [np.broadcast_to(p._on(idx), (len(idx),) + p.shape) for p in ps]
    return Dual(np.concatenate([p.v for p in ps], axis=ax), np.concatenate(dd, axis=ax + 1),
                idx, k)


def cumsum(x: Any) -> Any:
    """np.cumsum of a 1-D dual or array (numpy's own on an array)."""
    if not isinstance(x, Dual):
        return np.cumsum(x)
    return Dual(np.cumsum(x.v), np.cumsum(x.dense_derivatives(), axis=-1), x.idx, x.seeds)


def differences(x: Any) -> Any:
    """x[1:] - x[:-1] of a 1-D dual or array: np.diff (the same numbers bit for bit), on
    forward-mode numbers too."""
    x = x if isinstance(x, Dual) else np.asarray(x, dtype=float)
    return x[1:] - x[:-1]


def sin_cos(x: Any) -> tuple[Any, Any]:
    """(sin x, cos x) of an angle (rad): math's on a Python or numpy float scalar (the
    float path's rounding, bit for bit, as the geometry wrote it), numpy's ufuncs otherwise
    (arrays, :class:`Dual` and :class:`~bem_sheet.numerics.jet.Jet` numbers)."""
    if isinstance(x, (float, int, np.floating, np.integer)):
        return math.sin(x), math.cos(x)
    return np.sin(x), np.cos(x)


def is_dual(x: Any) -> bool:
    """True for a forward-mode number (a :class:`Dual`, or a jet over duals)."""
    return isinstance(x, Dual) or getattr(x, "second_order", False)


#: The ufuncs whose result is not differentiated (comparisons, tests, sign): they act on
#: the values alone.
BOOLEAN_UFUNCS = {"less", "less_equal", "greater", "greater_equal", "equal", "not_equal",
                  "isfinite", "isnan", "isinf", "signbit", "logical_and", "logical_or",
                  "logical_not", "sign"}

_DEG = np.pi / 180.0


def _select_first(need, out, a, b):
    pick = (out == a) | np.isnan(b) if np.ndim(out) else (out == a)
    return np.where(pick, 1.0, 0.0), np.where(pick, 0.0, 1.0)


def _power(need, o, a, b):
    da = b * np.power(a, b - 1.0) if need[0] else None
    db = o * np.log(np.where(np.asarray(a) > 0, a, 1.0)) if need[1] else None
    return da, db


def _divide(need, o, a, b):
    inv = 1.0 / b
    return inv, (-o * inv if need[1] else None)


def _arctan2(need, o, y, x):
    r2 = x * x + y * y
    return (x / r2 if need[0] else None), (-y / r2 if need[1] else None)


#: The chain rule of each differentiated ufunc: d out / d input for each input (None: not
#: needed or no dependence; "id": the identity), given which inputs carry derivatives
#: (``need``). :mod:`.jet` evaluates the same rules on dual numbers.
DERIVATIVE_RULES = {
    "add": lambda n, o, a, b: ("id", "id"),
    "subtract": lambda n, o, a, b: ("id", -1.0),
    "multiply": lambda n, o, a, b: (b, a),
    "true_divide": _divide,
    "divide": _divide,
    "power": _power,
    "negative": lambda n, o, a: (-1.0,),
    "positive": lambda n, o, a: ("id",),
    "absolute": lambda n, o, a: (np.sign(a),),
    "sqrt": lambda n, o, a: (0.5 / o,),
    "square": lambda n, o, a: (2.0 * a,),
    "exp": lambda n, o, a: (o,),
    "log": lambda n, o, a: (1.0 / a,),
    "sin": lambda n, o, a: (np.cos(a),),
    "cos": lambda n, o, a: (-np.sin(a),),
    "tan": lambda n, o, a: (1.0 + o * o,),
    "arctan": lambda n, o, a: (1.0 / (1.0 + a * a),),
    "arccos": lambda n, o, a: (-1.0 / np.sqrt(1.0 - a * a),),
    "arcsin": lambda n, o, a: (1.0 / np.sqrt(1.0 - a * a),),
    "arctan2": _arctan2,
    "hypot": lambda n, o, a, b: (a / o, b / o),
    "radians": lambda n, o, a: (_DEG,),
    "deg2rad": lambda n, o, a: (_DEG,),
    "degrees": lambda n, o, a: (1.0 / _DEG,),
    "rad2deg": lambda n, o, a: (1.0 / _DEG,),
    "floor": lambda n, o, a: (None,),
    "minimum": _select_first,
    "maximum": _select_first,
    "fmin": _select_first,
    "fmax": _select_first,
}
