"""Vectorised bracketing root finders: one root per element of an array of brackets.

* :func:`chandrupatla` -- Chandrupatla's (1997) hybrid of inverse quadratic
  interpolation and bisection, with the elements that have converged leaving the active
  set.
* :func:`brent` -- Brent's (1973) method, step for step as scipy's ``brentq``, so that
  where a bracket holds several roots each element reaches the one ``brentq`` reaches.
* :func:`warm_brackets` -- brackets for the roots at a parameter value from the roots
  at neighbouring values (the straight line and the quadratic through them).

The functions know nothing of what they solve: ``f(x, sel)`` evaluates the function at
``x`` for the elements ``sel`` (indices into the bracket arrays), so the caller can
evaluate only the elements still open.

References
----------
T. R. Chandrupatla, "A new hybrid quadratic/bisection algorithm for finding the zero of a
nonlinear function without using derivatives", Advances in Engineering Software 28(3),
145-149, 1997.

R. P. Brent, "Algorithms for Minimization without Derivatives", Prentice-Hall, 1973,
chapter 4.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

#: A function of the bracket arrays' elements: ``f(x, sel)`` is f at ``x`` for the
#: elements ``sel`` (indices into the bracket arrays), an array like ``x``.
ElementFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]

#: Told as elements stop (:func:`chandrupatla`'s ``on_stop``): (their indices, their
#: positions in the last call of f).
StopCallback = Callable[[np.ndarray, np.ndarray], None]


class WorkArrays(Protocol):
    """Work arrays kept from one call to the next: ``work(name, m, dtype)`` is a writable
    array of ``m`` entries, the same memory on every request of ``name`` (its values on
    return are whatever the last user left there)."""

    def __call__(self, name: str, m: int, dtype: type = float) -> np.ndarray: ...


def _new_array(name: str, m: int, dtype: type = float) -> np.ndarray:
    """A fresh array (:class:`WorkArrays` without keeping anything)."""
    return np.empty(m, dtype)


#: Chandrupatla's state, work arrays and flags (names of its :class:`WorkArrays`; the
#: caller's own evaluations must not use names starting ``ch_``).
_CH_STATE = ("ch_x1", "ch_f1", "ch_x2", "ch_f2", "ch_x3", "ch_f3", "ch_t")
_CH_WORK = ("ch_xt", "ch_dx", "ch_tl", "ch_am", "ch_u", "ch_u2", "ch_u3", "ch_u4")
_CH_FLAGS = ("ch_same", "ch_b", "ch_stop", "ch_best1")

#: From this many elements up the root finder works in place and selects with bit masks
#: (numpy.where mispredicts its branches on a random mask); below, numpy.where and new
#: arrays cost less than the extra calls.
SELECT_BITS_MIN = 4096


def chandrupatla(f: ElementFunction, lo: np.ndarray, hi: np.ndarray,
                 f_lo: np.ndarray | None = None, f_hi: np.ndarray | None = None, *,
                 xatol: float = 1e-13, fatol: float = 1e-14, maxiter: int = 200,
                 x3: np.ndarray | None = None, f3: np.ndarray | None = None,
                 x_first: np.ndarray | None = None, on_stop: StopCallback | None = None,
                 scratch: WorkArrays | None = None, x_scale: float = np.pi
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Find one root in each bracket [lo, hi] by Chandrupatla's method [1]_, vectorised.

    Parameters
    ----------
    f : callable
        ``f(x, sel)``: the function at ``x`` for the elements ``sel`` (indices into
        ``lo``). Elements that have converged leave the active set, so each iteration
        evaluates only the elements still open.
    lo, hi : numpy.ndarray
        The brackets' ends (float arrays of one length n).
    f_lo, f_hi : numpy.ndarray, optional
        f at ``lo`` and ``hi``, of opposite sign (or one zero); computed here if not given.
    xatol : float
        Absolute tolerance on the root (units of x).
    fatol : float
        An element stops when |f| <= ``fatol`` (units of f).
    maxiter : int
        Most iterations.
    x3, f3 : numpy.ndarray, optional
        A third point beyond ``hi``, already evaluated, with f3 of f(hi)'s sign: the first
        step is then inverse quadratic through the three points where Chandrupatla's test
        finds that safe (nan where there is none).
    x_first : numpy.ndarray, optional
        The first point to evaluate, where it lies inside the bracket.
    on_stop : callable, optional
        ``on_stop(finished, stop)``, called as elements finish: ``finished`` their indices,
        ``stop`` their positions in the last call of ``f``, so the caller can keep what it
        computed with f at the root. The root is then the last point evaluated.
    scratch : WorkArrays, optional
        Work arrays for the iteration's state, kept by the caller from one call to the
        next (fresh arrays if not given); ``f`` must not use its names starting ``ch_``.
    x_scale : float
        The largest |x| of the brackets (default pi: angles in radians): the termination
        width adds the rounding of x itself, 4 eps ``x_scale``.

    Returns
    -------
    root : numpy.ndarray
        The bracket end of least |f| once the bracket is narrower than 2 (xatol + 4 eps
        ``x_scale``) or |f| <= ``fatol``; with ``on_stop``, the last point evaluated.
    converged : numpy.ndarray
        Bool: stopped within ``maxiter`` with a finite f.
    iterations : numpy.ndarray
        Iterations taken (int).
    f_root : numpy.ndarray
        f at ``root``.

    Notes
    -----
    The first step is by linear interpolation (or inverse quadratic, given ``x3``), each
    later one by inverse quadratic interpolation where Chandrupatla's test finds it safe,
    by bisection otherwise, kept at least the tolerance from both ends. From
    :data:`SELECT_BITS_MIN` open elements up the iteration works in place, with
    branch-free selects; below, with ``numpy.where`` and the state in one array
    (:func:`_chandrupatla_few`). The numbers are the same either way.

    References
    ----------
    .. [1] T. R. Chandrupatla, Advances in Engineering Software 28(3), 145-149, 1997.
    """
    n = lo.size
    all_idx = np.arange(n)
    f_lo = f(lo, all_idx) if f_lo is None else f_lo
    f_hi = f(hi, all_idx) if f_hi is None else f_hi
    lo_best = np.abs(f_lo) <= np.abs(f_hi)
    result = _Finished(root=np.where(lo_best, lo, hi), f_root=np.where(lo_best, f_lo, f_hi),
                       done=np.zeros(n, dtype=bool), nit=np.zeros(n, dtype=int),
                       on_stop=on_stop)
    result.done |= (f_lo == 0) | (f_hi == 0)  # exact at an end
    act = np.flatnonzero(~result.done)
    v = _work_arrays(scratch, act.size)
    state = _first_step(v, act, lo, hi, f_lo, f_hi, x3, f3, x_first)
    # termination width: xatol plus the rounding of x itself (|x| <= x_scale)
    tol = xatol + 4.0 * np.finfo(float).eps * x_scale
    it = 1
    with np.errstate(divide="ignore", invalid="ignore"):
        if act.size >= SELECT_BITS_MIN:
            act, it, state = _chandrupatla_in_place(f, act, v, state, maxiter, tol, fatol,
                                                    result)
        if act.size and it <= maxiter:  # few elements: the loop with the state in one array
            act = _chandrupatla_few(f, act, state, it, maxiter, tol, fatol, result)
    result.nit[act] = maxiter
    return result.root, result.done, result.nit, result.f_root


@dataclass
class _Finished:
    """What :func:`chandrupatla` returns, filled in as elements stop."""

    root: np.ndarray
    f_root: np.ndarray
    done: np.ndarray
    nit: np.ndarray
    on_stop: StopCallback | None

    def record(self, stop: np.ndarray, act: np.ndarray, it: int, x1: np.ndarray,
               f1: np.ndarray, x2: np.ndarray, f2: np.ndarray, am: np.ndarray,
               best1: np.ndarray | None) -> None:
        """The open elements ``act`` that stop at iteration ``it``: their root and f(root)
        (the bracket end of least |f|, ``best1`` where that is x1; or x1 itself with
        ``on_stop``, which is then told), done (|f| finite) and the iteration count."""
        at = np.flatnonzero(stop)  # indices gather faster than a mask
        finished = act.take(at)
        if self.on_stop is None:
            st1 = best1.take(at)
            self.root[finished] = np.where(st1, x1.take(at), x2.take(at))
            self.f_root[finished] = np.where(st1, f1.take(at), f2.take(at))
        else:
            self.root[finished], self.f_root[finished] = x1.take(at), f1.take(at)
            self.on_stop(finished, at)
        self.done[finished] = np.isfinite(am.take(at))
        self.nit[finished] = it


def _work_arrays(scratch: WorkArrays | None, m: int) -> dict[str, np.ndarray]:
    """:func:`chandrupatla`'s state, work arrays and flags, ``m`` entries each."""
    get = scratch if scratch is not None else _new_array
    v = {name: get(name, m, float) for name in _CH_STATE + _CH_WORK}
    v.update({name: get(name, m, bool) for name in _CH_FLAGS})
    v["ch_mask"] = get("ch_mask", m, np.int64)
    return v


def _first_step(v: dict[str, np.ndarray], act: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                f_lo: np.ndarray, f_hi: np.ndarray, x3: np.ndarray | None,
                f3: np.ndarray | None, x_first: np.ndarray | None
                ) -> tuple[np.ndarray, ...]:
    """:func:`chandrupatla`'s state (x1, f1 the newest point; x2, f2 the other bracket end;
    x3, f3 the point before; t the next step) for the open elements ``act``, in the work
    arrays ``v``: x1 = hi, x2 = lo, and the first step t by linear interpolation, or
    inverse quadratic through a given third point, or to a given first point."""
    m = act.size
    x1, f1, x2, f2, x3_, f3_, t_ = (v[k] for k in _CH_STATE)
    hi.take(act, out=x1, mode="wrap")
    f_hi.take(act, out=f1, mode="wrap")
    lo.take(act, out=x2, mode="wrap")
    f_lo.take(act, out=f2, mode="wrap")
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(f1 / (f1 - f2), 0.05, 0.95)  # first step: linear interpolation
    t = np.where(np.isfinite(t), t, 0.5)
    if x3 is None:
        np.copyto(x3_, x2)
        np.copyto(f3_, f2)
    else:
        np.asarray(x3, float).take(act, out=x3_, mode="wrap")
        np.asarray(f3, float).take(act, out=f3_, mode="wrap")
        with np.errstate(divide="ignore", invalid="ignore"):
            if m >= SELECT_BITS_MIN:  # in place, in the loop's work arrays (free here)
                t_iqi = _iqi_step(x1, f1, x2, f2, x3_, f3_, np.subtract(x2, x1, out=v["ch_dx"]),
                                  np.nan, out=v["ch_xt"],
                                  work=tuple(v[k] for k in ("ch_u", "ch_u2", "ch_u3", "ch_u4")),
                                  flags=(v["ch_b"], v["ch_same"], v["ch_mask"]))
            else:
                t_iqi = _iqi_step(x1, f1, x2, f2, x3_, f3_, x2 - x1, np.nan)
        ok = np.isfinite(t_iqi) & (t_iqi > 0.0) & (t_iqi < 1.0)
        t = np.where(ok, np.clip(t_iqi, 0.01, 0.99), t)
    if x_first is not None:  # the caller's first point, where it lies inside the bracket
        with np.errstate(divide="ignore", invalid="ignore"):
            t_first = (np.asarray(x_first, float)[act] - x1) / (x2 - x1)
        t = np.where(np.isfinite(t_first) & (t_first > 0.0) & (t_first < 1.0), t_first, t)
    np.copyto(t_, t)
    return x1, f1, x2, f2, x3_, f3_, t_


def _chandrupatla_in_place(f: ElementFunction, act: np.ndarray, v: dict[str, np.ndarray],
                           state: tuple[np.ndarray, ...], maxiter: int, tol: float,
                           fatol: float, result: _Finished
                           ) -> tuple[np.ndarray, int, tuple[np.ndarray, ...]]:
    """:func:`chandrupatla`'s iterations from the first while at least
    :data:`SELECT_BITS_MIN` elements are open: in place, in the work arrays ``v``, with
    branch-free selects (a fresh array per operation costs page faults, and
    ``numpy.where`` on a random mask mispredicts). Returns the elements still open, the
    next iteration's number and the state (x1, f1, x2, f2, x3, f3, t) of those elements."""
    x1, f1, x2, f2, x3, f3, t = state
    xt, dx, tl, am, u, u2, u3, u4 = (v[k] for k in _CH_WORK)
    same, b, stop, best1 = (v[k] for k in _CH_FLAGS)
    mask = v["ch_mask"]
    mk = mask
    m = act.size
    for it in range(1, maxiter + 1):
        np.subtract(x2, x1, out=xt)  # xt = x1 + t (x2 - x1)
        xt *= t
        xt += x1
        ft = f(xt, act)
        np.greater(ft, 0, out=b)
        np.greater(f1, 0, out=same)
        np.equal(b, same, out=same)  # the new point on x1's side
        np.copyto(mk, same)
        np.negative(mk, out=mk)  # all bits set where same
        _select(same, mk, x1, x2, x3)  # x3 = where(same, x1, x2)
        _select(same, mk, f1, f2, f3)
        _select(same, mk, x2, x1, x2)  # x2 = where(same, x2, x1)
        _select(same, mk, f2, f1, f2)
        x1, xt = xt, x1  # x1 <- xt: the two arrays swap roles
        np.copyto(f1, ft)
        if result.on_stop is None:
            np.abs(f1, out=am)
            np.abs(f2, out=u)
            np.less(am, u, out=best1)
            np.minimum(am, u, out=am)
        else:  # the root is x1: stop on its own |f|
            np.abs(f1, out=am)
        np.subtract(x2, x1, out=dx)
        np.abs(dx, out=tl)
        np.divide(tol, tl, out=tl)
        np.greater(tl, 0.5, out=stop)
        stop |= np.less_equal(am, fatol, out=b)
        stop |= np.logical_not(np.isfinite(am, out=b), out=b)
        # the next step, kept at least tol from x1 and x2 (np.clip with array bounds)
        _iqi_step(x1, f1, x2, f2, x3, f3, dx, 0.5, out=t, work=(u, u2, u3, u4),
                  flags=(b, same, mk))
        np.maximum(t, tl, out=t)
        np.subtract(1.0, tl, out=u)
        np.minimum(t, u, out=t)
        if stop.any():
            result.record(stop, act, it, x1, f1, x2, f2, am, best1)
            keep = np.flatnonzero(~stop)  # indices gather faster than a mask
            act = act[keep]
            m = keep.size
            # compact the state to the elements still open, each into the first m
            # entries of its own array (through u, which is free here)
            compact = []
            for arr in (x1, f1, x2, f2, x3, f3, t):
                arr.take(keep, out=u[:m], mode="wrap")
                arr = arr[:m]
                np.copyto(arr, u[:m])
                compact.append(arr)
            x1, f1, x2, f2, x3, f3, t = compact
            xt, dx, tl, am, u, u2, u3, u4 = (a[:m] for a in (xt, dx, tl, am, u, u2, u3, u4))
            same, b, stop, best1 = (a[:m] for a in (same, b, stop, best1))
            if m < SELECT_BITS_MIN:
                return act, it + 1, (x1, f1, x2, f2, x3, f3, t)
            mk = mask[:m]
    return act, maxiter + 1, (x1, f1, x2, f2, x3, f3, t)


def _chandrupatla_few(f: ElementFunction, act: np.ndarray, state: tuple[np.ndarray, ...],
                      it0: int, maxiter: int, tol: float, fatol: float, result: _Finished
                      ) -> np.ndarray:
    """:func:`chandrupatla`'s iterations ``it0`` to ``maxiter`` below
    :data:`SELECT_BITS_MIN` elements, with the same operations in the same order (so the
    same numbers), but the state (x1, f1, x2, f2, x3, f3, t) held as the rows of one
    array: the selects take two calls instead of four, and keeping the elements still
    open is one gather instead of seven, which is most of the cost of an iteration on a
    few hundred elements. Returns the indices still open at ``maxiter``."""
    S = np.stack(state)
    for it in range(it0, maxiter + 1):
        if act.size == 0:
            break
        x1, f1, x2, f2, x3, f3, t = S
        xt = x2 - x1  # xt = x1 + t (x2 - x1)
        xt *= t
        xt += x1
        ft = f(xt, act)
        same = np.equal(ft > 0, f1 > 0)  # the new point on x1's side
        newest, other = S[0:2], S[2:4]
        S[4:6] = np.where(same, newest, other)  # x3, f3 = where(same, x1, x2), (f1, f2)
        S[2:4] = np.where(same, other, newest)  # x2, f2 = where(same, x2, x1), (f2, f1)
        S[0], S[1] = xt, ft
        am = np.abs(f1)
        best1 = None
        if result.on_stop is None:
            u = np.abs(f2)
            best1 = am < u
            am = np.minimum(am, u)
        dx = x2 - x1
        tl = tol / np.abs(dx)
        stop = (tl > 0.5) | (am <= fatol) | ~np.isfinite(am)
        t_next = _iqi_step(x1, f1, x2, f2, x3, f3, dx, 0.5)
        np.maximum(t_next, tl, out=t_next)
        np.minimum(t_next, 1.0 - tl, out=t)  # kept at least tol from x1 and x2
        if stop.any():
            result.record(stop, act, it, x1, f1, x2, f2, am, best1)
            keep = np.flatnonzero(~stop)
            act = act.take(keep)
            S = S.take(keep, axis=1)
    return act


def _select(cond: np.ndarray, mask: np.ndarray | None, a: np.ndarray, b: np.ndarray,
            out: np.ndarray) -> None:
    """out = where(cond, a, b), bit for bit; ``out`` may be ``a`` but not ``b``. With
    ``mask`` (int64, -1 where cond, 0 elsewhere) branch-free, by bits."""
    if mask is None:
        np.copyto(out, np.where(cond, a, b))
        return
    o, bi = out.view(np.int64), b.view(np.int64)
    np.bitwise_xor(a.view(np.int64), bi, out=o)
    o &= mask
    o ^= bi


def _iqi_step(x1: np.ndarray, f1: np.ndarray, x2: np.ndarray, f2: np.ndarray, x3: np.ndarray,
              f3: np.ndarray, dx: np.ndarray, default: float, out: np.ndarray | None = None,
              work: tuple[np.ndarray, ...] | None = None,
              flags: tuple[np.ndarray, np.ndarray, np.ndarray | None] | None = None
              ) -> np.ndarray:
    """Chandrupatla's next step t (x = x1 + t (x2 - x1), ``dx`` = x2 - x1) by inverse
    quadratic interpolation through the three points, where his test finds it safe;
    ``default`` elsewhere (0.5: bisect). Where the test passes, t is finite.

    ``out``, ``work`` (four float arrays) and ``flags`` (two bool arrays and an int64 one
    or None, see :func:`_select`), all of x1's length, make it work in place; the numbers
    are the same either way."""
    if out is None:
        d21, d31, d23 = f2 - f1, f3 - f1, f2 - f3
        xi = -dx / (x3 - x2)  # (x1 - x2) / (x3 - x2)
        ph = d21 / d23  # (f1 - f2) / (f3 - f2)
        iqi = (ph * ph < xi) & ((1.0 - ph) ** 2 < 1.0 - xi)
        t = f1 * (f3 / (d21 * d23) - (x3 - x1) / dx * f2 / (d31 * d23))
        return np.where(iqi, t, default)
    d21, d23, xi, sq = work
    ok, ok2, mk = flags
    t = out
    np.subtract(f2, f1, out=d21)
    np.subtract(f2, f3, out=d23)
    np.subtract(x3, x2, out=xi)
    np.divide(dx, xi, out=xi)
    np.negative(xi, out=xi)  # (x1 - x2) / (x3 - x2)
    np.divide(d21, d23, out=t)  # ph = (f1 - f2) / (f3 - f2)
    np.less(np.multiply(t, t, out=sq), xi, out=ok)  # ph^2 < xi
    np.subtract(1.0, xi, out=xi)
    np.subtract(1.0, t, out=t)
    np.multiply(t, t, out=t)
    ok &= np.less(t, xi, out=ok2)  # (1 - ph)^2 < 1 - xi
    # t = f1 (f3 / (d21 d23) - (x3 - x1) / dx f2 / (d31 d23)), in that order of operations
    np.subtract(x3, x1, out=xi)
    xi /= dx
    xi *= f2
    np.multiply(d21, d23, out=t)
    np.divide(f3, t, out=t)
    np.subtract(f3, f1, out=d21)  # d31
    d21 *= d23
    xi /= d21
    t -= xi
    t *= f1
    if mk is None:
        np.copyto(t, np.where(ok, t, default))
        return t
    np.copyto(mk, ok)
    np.negative(mk, out=mk)
    np.copyto(d23, default)
    _select(ok, mk, t, d23, t)
    return t


#: scipy.optimize.brentq's default tolerances (xtol, rtol = 4 eps).
BRENT_XTOL = 2e-12
BRENT_RTOL = 4.0 * np.finfo(float).eps


def brent(f: ElementFunction, xa: np.ndarray, xb: np.ndarray, fa: np.ndarray,
          fb: np.ndarray, *, xtol: float = BRENT_XTOL, rtol: float = BRENT_RTOL,
          maxiter: int = 100) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Find one root in each bracket by Brent's method [1]_, vectorised, step for step as
    scipy's ``brentq`` (scipy/optimize/Zeros/brentq.c).

    For each element the sequence of points is ``brentq``'s, so where a bracket holds
    several roots the root is the one ``brentq`` reaches.

    Parameters
    ----------
    f : callable
        As for :func:`chandrupatla` (indices into ``xa``).
    xa, xb : numpy.ndarray
        The brackets' ends.
    fa, fb : numpy.ndarray
        f at ``xa`` and ``xb``, of opposite sign (or one zero).
    xtol, rtol : float
        The tolerance on the root, xtol + rtol |x| (``brentq``'s defaults: 2e-12 and
        4 eps).
    maxiter : int
        Most iterations.

    Returns
    -------
    root : numpy.ndarray
        The root (the last iterate where an element did not converge).
    converged : numpy.ndarray
        Bool: within ``maxiter``.
    iterations : numpy.ndarray
        Iterations taken (int).

    References
    ----------
    .. [1] R. P. Brent, Algorithms for Minimization without Derivatives, Prentice-Hall,
       1973, chapter 4.
    """
    n = xa.size
    xpre, xcur = np.array(xa, float), np.array(xb, float)
    fpre, fcur = np.array(fa, float), np.array(fb, float)
    xblk, fblk = np.zeros(n), np.zeros(n)
    spre, scur = np.zeros(n), np.zeros(n)
    root = np.where(fpre == 0, xpre, xcur)
    done = (fpre == 0) | (fcur == 0)
    conv = done.copy()
    nit = np.zeros(n, dtype=int)
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(maxiter):
            a = np.flatnonzero(~done)
            if a.size == 0:
                break
            nit[a] += 1
            xp, xc, xb_, fp, fc, fb_ = xpre[a], xcur[a], xblk[a], fpre[a], fcur[a], fblk[a]
            sp, sc = spre[a], scur[a]
            new = (fp != 0) & (fc != 0) & (np.signbit(fp) != np.signbit(fc))
            xb_ = np.where(new, xp, xb_)
            fb_ = np.where(new, fp, fb_)
            sp = np.where(new, xc - xp, sp)
            sc = np.where(new, xc - xp, sc)
            swap = np.abs(fb_) < np.abs(fc)
            xp, xc, xb_ = np.where(swap, xc, xp), np.where(swap, xb_, xc), \
                np.where(swap, xc, xb_)
            fp, fc, fb_ = np.where(swap, fc, fp), np.where(swap, fb_, fc), \
                np.where(swap, fc, fb_)
            delta = (xtol + rtol * np.abs(xc)) / 2
            sbis = (xb_ - xc) / 2
            stop = (fc == 0) | (np.abs(sbis) < delta)
            interp = (np.abs(sp) > delta) & (np.abs(fc) < np.abs(fp))
            linear = xp == xb_
            dpre = (fp - fc) / (xp - xc)
            dblk = (fb_ - fc) / (xb_ - xc)
            stry = np.where(linear, -fc * (xc - xp) / (fc - fp),
                            -fc * (fb_ * dblk - fp * dpre) / (dblk * dpre * (fb_ - fp)))
            good = interp & (2 * np.abs(stry) < np.minimum(np.abs(sp), 3 * np.abs(sbis) - delta))
            sp, sc = np.where(good, sc, sbis), np.where(good, stry, sbis)
            xp, fp = xc, fc
            xn = np.where(np.abs(sc) > delta, xc + sc,
                          xc + np.where(sbis > 0, delta, -delta))
            fin = a[stop]
            root[fin], conv[fin], done[fin] = xc[stop], True, True
            go = ~stop
            a, xn = a[go], xn[go]
            xpre[a], fpre[a], xblk[a], fblk[a] = xp[go], fp[go], xb_[go], fb_[go]
            spre[a], scur[a], xcur[a] = sp[go], sc[go], xn
            if a.size:
                fcur[a] = f(xn, a)
    rest = ~done
    root[rest] = xcur[rest]
    return root, conv, nit


def warm_brackets(x: np.ndarray, x_a: np.ndarray, phi_a: np.ndarray, x_b: np.ndarray,
                  phi_b: np.ndarray, x_c: np.ndarray | None = None,
                  phi_c: np.ndarray | None = None, margin: float = 1e-12
                  ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Brackets for each element's root at a parameter value ``x`` from its roots at
    neighbouring values, tightest first.

    Parameters
    ----------
    x : numpy.ndarray
        The parameter value (any unit) at which the roots are wanted.
    x_a, phi_a, x_b, phi_b : numpy.ndarray
        The roots ``phi_a``, ``phi_b`` (units of the root) at ``x_a <= x <= x_b``. The x
        arrays broadcast against the root arrays (one x per row, one root per element:
        shapes (m, 1) and (m, n)).
    x_c, phi_c : numpy.ndarray, optional
        The roots at a third value ``x_c``.
    margin : float
        Widens every bracket on both sides (covers the roots' own tolerance).

    Returns
    -------
    list of (numpy.ndarray, numpy.ndarray)
        Pairs (lo, hi), tightest first:

        * tight (given the third point): q +- (2 |q - l| + |phi_b - phi_a| / 100 +
          ``margin``) within the wide one, with q the quadratic through the three points
          at x (Newton's form) and l the straight line between a and b. Their
          difference estimates l's error, which is q's error at the previous order; the
          hundredth of the spread covers kinks (e.g. of a piecewise-linear table in the
          function) that the quadratic does not follow;
        * wide: [min(phi_a, phi_b) - margin, max(phi_a, phi_b) + margin], which holds
          the root wherever it moves monotonically with x between x_a and x_b.

    Notes
    -----
    A bracket holds a root only where the function changes sign between its ends: the
    caller checks that at each and goes on to the next where it does not.
    """
    x, x_a, x_b = (np.asarray(v, dtype=float) for v in (x, x_a, x_b))
    phi_a = np.asarray(phi_a, dtype=float)
    phi_b = np.asarray(phi_b, dtype=float)
    wide = (np.minimum(phi_a, phi_b) - margin, np.maximum(phi_a, phi_b) + margin)
    if x_c is None or phi_c is None:
        return [wide]
    x_c = np.asarray(x_c, dtype=float)
    span = x_b - x_a
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(span > 0, (phi_b - phi_a) / span, 0.0)
        line = phi_a + slope * (x - x_a)
        # Newton's form: q = l + (phi_c - l(x_c)) (x - x_a)(x - x_b) / ((x_c - x_a)(x_c - x_b))
        bend = (np.asarray(phi_c, dtype=float) - (phi_a + slope * (x_c - x_a))) * \
            ((x - x_a) * (x - x_b) / ((x_c - x_a) * (x_c - x_b)))
    q = line + bend
    half = 2.0 * np.abs(bend) + 0.01 * np.abs(phi_b - phi_a) + margin
    tight = (np.maximum(q - half, wide[0]), np.minimum(q + half, wide[1]))
    return [tight, wide]
