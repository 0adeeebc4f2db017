"""The two solvers of the blade-element momentum equations (docs/theory.md section 3).

Both share the element equations of :mod:`bem_sheet.hawt.kernel`:

* :func:`solve_bracket` -- Ning's one-equation residual in the inflow angle phi
  (Ning 2014; docs/theory.md section 3), solved with a bracketing root finder
  (Chandrupatla's method, vectorised: :func:`bem_sheet.numerics.roots.chandrupatla`).
  It covers the windmill region phi in (0, pi/2], the propeller-brake region phi in
  [-pi/4, 0) and phi in (pi/2, pi). This module finds the brackets (Ning's, tighter
  ones inside them, ones from a table of the residual on sweeps); the root finders
  themselves know nothing of rotors and live in :mod:`bem_sheet.numerics.roots`.
* :func:`solve_fixed_point` -- Swift's spreadsheet iteration: start from a = 0.333,
  compute a_new (eq. 5.8, with the refinements of section 7), relax, repeat.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..numerics.roots import SELECT_BITS_MIN, brent, chandrupatla
from .element import induction_factors, relative_velocity
from .kernel import (
    ElementLoads,
    ElementProblem,
    element_quantities,
    element_state,
    residual,
    residual_from,
    residual_parts,
)
from .workspace import thread_scratch

#: What :func:`solve_bracket` keeps of the element quantities (kernel.element_quantities) at each root.
_KEPT = ("k", "F", "kp", "cn", "c_inplane")

#: Small angle that keeps the bracket ends off sin(phi) = 0 and cos(phi) = 0 (rad).
PHI_EPS = 1e-6


# --------------------------------------------------------------------------- solvers


@dataclass(frozen=True, eq=False)
class ElementSolution:
    """Per-element solution: Table 2 state, convergence flag, iterations, residual."""

    state: ElementLoads  # an ElementState unless solved with full_state=False
    converged: np.ndarray
    iterations: np.ndarray
    residual: np.ndarray
    method: str
    history: np.ndarray | None = None  # fixed point: (steps + 1, 2, N) of (a, a')


def solve_bracket(p: ElementProblem, maxiter: int = 200, xatol: float = 1e-13, *,
                  full_state: bool = True,
                  phi_brackets: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                  elements_per_point: int | None = None) -> ElementSolution:
    """Solve every element with Ning's residual and a bracketing root finder.

    Parameters
    ----------
    p : ElementProblem
        The elements (one per operating point, blade section and sector).
    maxiter : int
        Most root-finder iterations per element.
    xatol : float
        Absolute tolerance on the inflow angle phi (rad).
    full_state : bool
        True: the whole Table 2 state, evaluated again from (a, a'); False (sweeps): the
        loads at the root only.
    phi_brackets : sequence of (numpy.ndarray, numpy.ndarray), optional
        Brackets (lo, hi; rad, nan where there is none) known from elsewhere, tried first.
    elements_per_point : int, optional
        The elements come in blocks of that many, one per operating point.

    Returns
    -------
    ElementSolution
        At each root: a, a', phi (rad), V_rel (m/s), C_N and the in-plane coefficient
        (``ct``, eq. 5.7); converged flags, root-finder iterations and Ning's residual
        R(phi) there (docs/theory.md section 3, dimensionless); method "bracket".

    Notes
    -----
    Brackets are tried in Ning's order: (0, pi/2], in three pieces, the tightest first
    (:func:`_windmill_brackets`: [atan((2/3)/lambda_r), atan(1/lambda_r)] holds every root
    with 0 <= a <= 1/3, a' >= 0); where the ends of (0, pi/2] have the same sign, the
    largest-phi sign change found by a scan inside it; then the
    propeller-brake region [-pi/4, 0) where R(-pi/4) < 0 < R(0-) (Ning's condition), then
    (pi/2, pi). Elements with no sign change in any
    of them are not converged: they get the phi of least |residual| on a scan and are
    flagged.

    ``phi_brackets`` (pairs lo, hi; rad, nan where there is none) are brackets known from
    elsewhere, e.g. from the roots of the same element at neighbouring operating points
    (the power curve's pitch iteration, :func:`bem_sheet.numerics.roots.warm_brackets`),
    tried in turn: where the
    residual rises through zero in one (R(lo) <= 0 <= R(hi)), the root finder starts
    there, and Ning's brackets are tried only for the elements none of them holds.

    ``elements_per_point`` says that the elements come in blocks of that many, one per
    operating point (as rotor.build_problem lays them out). Where the blocks differ only in
    the local speed ratio and the pitch (checked, :func:`_block_groups`: sweeps over tip
    speed ratio, Cp surfaces, the power curve's fine pitch and pitch steps) and there are
    at least :data:`TABLE_MIN_POINTS_FEW` of them per pitch, the windmill roots are
    bracketed from one table of the residual per element and pitch
    (:func:`_tabulated_brackets`), tightly and without evaluating each element at its
    bracket ends; Ning's brackets then serve only the elements the table does not settle.
    The roots are the same (to the root finder's tolerance).

    Where an element has several roots in (0, pi/2] (docs/theory.md section 9.8), the root
    is the one this path reaches, which a sweep's table and a point solve need not share.
    With ``p.switches.root_choice == "ning"`` none of the above is used: every element
    gets Ning's bracket as CCBlade chooses it (:func:`_ning_brackets`) and Brent's method
    step for step as scipy's ``brentq`` (:func:`bem_sheet.numerics.roots.brent`), so that
    the root depends on the element alone and is CCBlade's.

    The root finder is bem_sheet's own vectorised Chandrupatla
    (:func:`bem_sheet.numerics.roots.chandrupatla`), not
    ``scipy.optimize.elementwise.find_root`` (the same method, scipy >= 1.15): find_root
    cannot take the residuals at the bracket ends that the bracketing already computed
    (it evaluates them again) and its general machinery costs more per step.
    benchmarks/bench_root_finder.py measures the two on the NREL 5MW sweep.
    """
    n = p.size
    ning = p.switches.root_choice == "ning"
    found, lo, hi, r_lo, r_hi, x3, f3 = _find_brackets(p, ning, phi_brackets,
                                                       elements_per_point)
    phi = np.zeros(n)
    res = np.full(n, np.inf)
    converged = np.zeros(n, dtype=bool)
    iterations = np.zeros(n, dtype=int)
    # the loads at each root, kept from the root finder's last evaluation there
    kept = {name: np.full(n, np.nan) for name in _KEPT}
    have = np.zeros(n, dtype=bool)
    if found.any():
        idx = np.flatnonzero(found)
        if ning:
            x, ok, nit = brent(lambda x, sel: residual(x, p.take(idx[sel], residual_only=True)),
                               lo[idx], hi[idx], r_lo[idx], r_hi[idx])
            fx = residual(x, p.take(idx, residual_only=True))
        else:
            x, ok, nit, fx = _chandrupatla_roots(p, idx, lo, hi, r_lo, r_hi, x3, f3, maxiter,
                                                 xatol, kept, have)
        phi[idx] = x
        res[idx] = fx
        converged[idx] = ok
        iterations[idx] = nit
    missing = ~found | ~converged
    if missing.any():
        phi[missing], res[missing] = _least_residual_scan(p.take(missing))
    redo = np.flatnonzero(missing | ~have)  # roots at a bracket end, and the scanned ones
    if redo.size:
        q = element_quantities(phi[redo], p.take(redo, residual_only=True))
        for name in _KEPT:
            kept[name][redo] = q[name]
    a, ap = induction_factors(kept["k"], kept["kp"], kept["F"], phi, p.switches.high_induction,
                              p.switches.tangential_induction)
    if full_state:
        state = element_state(a, ap, p)
    else:  # loads at the root itself (sweeps): skips re-evaluating Swift's chain from (a, a')
        v_rel = relative_velocity(p.vx, p.vy, a, ap)
        state = ElementLoads(a=a, a_prime=ap, phi=phi, v_rel=v_rel, cn=kept["cn"],
                             c_inplane=kept["c_inplane"])
    finite = np.all([np.isfinite(v) for v in state.arrays().values()], axis=0)
    return ElementSolution(state, converged & finite, iterations, res, "bracket")


def _find_brackets(p: ElementProblem, ning: bool,
                   phi_brackets: Sequence[tuple[np.ndarray, np.ndarray]] | None,
                   elements_per_point: int | None) -> tuple[np.ndarray, ...]:
    """:func:`solve_bracket`'s brackets, in its order: (found, lo, hi, R(lo), R(hi), x3,
    f3), with x3, f3 a third point for the root finder's first step where known (nan
    elsewhere). With ``ning``, Ning's bracket as CCBlade chooses it and nothing else."""
    n = p.size
    x3 = np.full(n, np.nan)  # a third point for the root finder's first step, where known
    f3 = np.full(n, np.nan)
    if ning:  # Ning's bracket and Brent's path, element by element (no table, no given brackets)
        found, lo, hi, r_lo, r_hi = _ning_brackets(p)
        return found, lo, hi, r_lo, r_hi, x3, f3
    lo = np.full(n, np.nan)
    hi = np.full(n, np.nan)
    r_lo = np.full(n, np.nan)
    r_hi = np.full(n, np.nan)
    found = np.zeros(n, dtype=bool)
    groups = _block_groups(p, elements_per_point, TABLE_MIN_POINTS_FEW) \
        if elements_per_point else None
    if groups is not None:
        _tabulated_brackets(p, elements_per_point, groups, found, lo, hi, r_lo, r_hi, x3, f3)
    for given in phi_brackets or ():
        _given_bracket(p, given, found, lo, hi, r_lo, r_hi)
    rest = np.flatnonzero(~found)
    if rest.size == n:
        decided = _windmill_brackets(p, found, lo, hi, r_lo, r_hi, x3, f3)
    else:  # Ning's brackets for the elements the given bracket does not hold
        decided = np.ones(n, dtype=bool)
        if rest.size:
            arrays = (found, lo, hi, r_lo, r_hi, x3, f3)
            parts = [a[rest] for a in arrays]
            decided[rest] = _windmill_brackets(p.take(rest), *parts)
            for a, part in zip(arrays, parts, strict=True):
                a[rest] = part
    ends = (found, lo, hi, r_lo, r_hi)
    # a residual not finite at phi0 or phi_u
    _try_bracket(p, *ends, PHI_EPS, np.pi / 2, skip=decided)
    _scan_windmill(p, found, lo, hi, r_lo, r_hi)
    # Ning 2014 (and CCBlade): the propeller-brake root only where R(-pi/4) < 0 < R(-eps);
    # a sign change the other way round is the pole of a' (a' of order 100), not a root
    _try_bracket(p, *ends, -np.pi / 4, -PHI_EPS, rising=True)
    _try_bracket(p, *ends, np.pi / 2, np.pi - PHI_EPS)
    return found, lo, hi, r_lo, r_hi, x3, f3


def _holds_root(r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Where the residuals ``r_a``, ``r_b`` at a bracket's two ends are finite and differ
    in sign (or one is zero): the bracket holds a root."""
    return np.isfinite(r_a) & np.isfinite(r_b) & (np.sign(r_a) * np.sign(r_b) <= 0)


def _try_bracket(p: ElementProblem, found: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 r_lo: np.ndarray, r_hi: np.ndarray, b_lo: float, b_hi: float,
                 skip: np.ndarray | None = None, rising: bool = False) -> None:
    """Take the bracket [``b_lo``, ``b_hi``] (rad) for the elements not found yet (nor in
    ``skip``) whose residual changes sign there (with ``rising``: from below zero to
    above it). Updates the arrays in place."""
    todo = ~found if skip is None else ~found & ~skip
    if not todo.any():
        return
    cand = np.flatnonzero(todo)
    f_lo, f_hi = _residual_at_ends(p, cand, np.full(cand.size, b_lo),
                                   np.full(cand.size, b_hi))
    ok = _holds_root(f_lo, f_hi)
    if rising:
        ok &= (f_lo < 0) & (f_hi > 0)
    idx = cand[ok]
    lo[idx], hi[idx] = b_lo, b_hi
    r_lo[idx], r_hi[idx] = f_lo[ok], f_hi[ok]
    found[idx] = True


def _chandrupatla_roots(p: ElementProblem, idx: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                        r_lo: np.ndarray, r_hi: np.ndarray, x3: np.ndarray, f3: np.ndarray,
                        maxiter: int, xatol: float, kept: dict[str, np.ndarray],
                        have: np.ndarray) -> tuple[np.ndarray, ...]:
    """The roots of the bracketed elements ``idx`` by Chandrupatla's method, in this
    thread's work arrays; the element quantities :data:`_KEPT` at each root are kept from
    the root finder's last evaluation there into ``kept`` (``have`` set where they are).
    Returns (root, converged, iterations, residual at the root)."""
    last: dict[str, object] = {}
    work = thread_scratch()

    def f(x: np.ndarray, sel: np.ndarray) -> np.ndarray:
        # the active set changes only when elements finish: slice the problem then only
        big = sel.size >= SELECT_BITS_MIN  # work arrays pay off on many elements only
        if last.get("sel") is not sel:
            last["sel"], last["sub"] = sel, p.take(idx[sel], residual_only=True,
                                                   scratch=work if big else None)
        q = last["q"] = element_quantities(x, last["sub"], reuse=True)
        return residual_from(q, x, last["sub"], out=work("residual", x.size) if big else None)

    def keep(finished: np.ndarray, stop: np.ndarray) -> None:
        q, at = last["q"], idx[finished]
        for name in _KEPT:
            kept[name][at] = q[name].take(stop)
        have[at] = True

    return chandrupatla(f, lo[idx], hi[idx], r_lo[idx], r_hi[idx], xatol=xatol,
                        maxiter=maxiter, x3=x3[idx], f3=f3[idx], on_stop=keep, scratch=work)


def _least_residual_scan(sub: ElementProblem) -> tuple[np.ndarray, np.ndarray]:
    """For elements with no root found: the phi of least |residual| on a scan of
    [-pi/4, pi) (rad) and that |residual|."""
    grid = np.linspace(-np.pi / 4, np.pi - PHI_EPS, 721)
    grid = grid[np.abs(grid) > PHI_EPS]
    best = np.full(sub.size, np.pi / 4)
    best_val = np.full(sub.size, np.inf)
    for g in grid:  # a loop over scan angles, vectorized across elements
        val = np.abs(residual(np.full(sub.size, g), sub))
        better = np.isfinite(val) & (val < best_val)
        best[better], best_val[better] = g, val[better]
    return best, best_val


def _ning_brackets(p: ElementProblem) -> tuple[np.ndarray, ...]:
    """Ning's (2014) bracket for each element, as CCBlade chooses it: (eps, pi/2); where its
    ends have the same sign, (-pi/4, -eps) if R(-pi/4) < 0 < R(-eps), else (pi/2, pi - eps).
    Returns (found, lo, hi, R(lo), R(hi)); found where the chosen ends differ in sign."""
    n = p.size
    lo, hi = np.full(n, PHI_EPS), np.full(n, np.pi / 2)
    r_lo, r_hi = _residual_at_ends(p, None, lo, hi)
    other = ~(r_lo * r_hi <= 0)  # CCBlade: the other brackets where the product is > 0
    if other.any():
        cand = np.flatnonzero(other)
        f_a, f_b = _residual_at_ends(p, cand, np.full(cand.size, -np.pi / 4),
                                     np.full(cand.size, -PHI_EPS))
        brake = (f_a < 0) & (f_b > 0)
        lo[cand] = np.where(brake, -np.pi / 4, np.pi / 2)
        hi[cand] = np.where(brake, -PHI_EPS, np.pi - PHI_EPS)
        r_lo[cand], r_hi[cand] = np.where(brake, f_a, np.nan), np.where(brake, f_b, np.nan)
        back = cand[~brake]
        if back.size:
            r_lo[back], r_hi[back] = _residual_at_ends(p, back, lo[back], hi[back])
    found = _holds_root(r_lo, r_hi)
    return found, lo, hi, r_lo, r_hi


def _residual_at_ends(p: ElementProblem, idx: np.ndarray | None, phi_lo: np.ndarray,
                      phi_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The residual of the elements ``idx`` of ``p`` (None: all) at both ends of their
    brackets: below :data:`SELECT_BITS_MIN` elements in one evaluation of both stacked
    (the residual is element by element, so the numbers are the same; few elements cost
    mostly the evaluation's fixed part), above in two."""
    n = phi_lo.size
    if n < SELECT_BITS_MIN:
        rows = np.arange(n) if idx is None else idx
        both = residual(np.concatenate([phi_lo, phi_hi]),
                        p.take(np.concatenate([rows, rows]), residual_only=True))
        return both[:n], both[n:]
    sub = p if idx is None else p.take(idx, residual_only=True)
    return residual(phi_lo, sub), residual(phi_hi, sub)


def _given_bracket(p: ElementProblem, given: tuple[np.ndarray, np.ndarray],
                   found: np.ndarray, lo: np.ndarray, hi: np.ndarray, r_lo: np.ndarray,
                   r_hi: np.ndarray) -> None:
    """Take one of solve_bracket's ``phi_brackets`` where the residual rises through zero
    in it, for the elements not found yet."""
    b_lo, b_hi = (np.asarray(b, dtype=float) for b in given)
    cand = np.flatnonzero(~found & np.isfinite(b_lo) & np.isfinite(b_hi) & (b_lo < b_hi))
    if cand.size == 0:
        return
    f_lo, f_hi = _residual_at_ends(p, cand, b_lo[cand], b_hi[cand])
    ok = (f_lo <= 0) & (f_hi >= 0)  # false where either is nan
    idx = cand[ok]
    lo[idx], hi[idx], r_lo[idx], r_hi[idx] = b_lo[idx], b_hi[idx], f_lo[ok], f_hi[ok]
    found[idx] = True


#: The fewest operating points per pitch, sharing one block of elements (solve_bracket's
#: ``elements_per_point``), for which their windmill roots are bracketed from a table
#: of the residual (:func:`_tabulated_brackets`) with TABLE_PHI_POINTS angles and the
#: airfoil tables' kinks (sweeps over tip speed ratio).
TABLE_MIN_POINTS = 256

#: Evenly spaced angles of that table in [PHI_EPS, pi/2]; the airfoil tables' angles of
#: attack that fall in the range are added, so the residual is smooth in every cell.
TABLE_PHI_POINTS = 256

#: The fewest points per pitch for a table at all; below TABLE_MIN_POINTS (the power
#: curve's fine pitch and pitch steps, a Cp surface's columns) it has
#: TABLE_PHI_POINTS_FEW angles and no kinks (measured cheaper there: the kinks
#: would double the table).
TABLE_MIN_POINTS_FEW = 24

#: Angles of the table below TABLE_MIN_POINTS points per pitch.
TABLE_PHI_POINTS_FEW = 32

#: Their spacing: phi = PHI_EPS + (pi/2 - PHI_EPS) u ** 1.5 for even u, cells narrower
#: at small phi, where the roots of elements at high local speed ratios lie (the power
#: curve's cut-in winds at minimum rotor speed: phi of 0.01-0.05 rad, a single even cell
#: wide), which saves the root finder a step there.
TABLE_FEW_SPACING_POWER = 1.5


def _block_groups(p: ElementProblem, per_point: int, min_points: float = 2.0
                  ) -> tuple[np.ndarray, np.ndarray] | None:
    """Blocks of ``per_point`` elements (one per operating point) grouped by pitch:
    (the group of each block, the first block of each group), when the blocks' residuals
    differ only through the local speed ratio and the pitch, i.e. every other constant
    of the residual and the airfoil repeat from block to block, and blocks with the
    same pitch have the same theta = twist + pitch everywhere; and when there are at
    least ``min_points`` blocks per group on average (checked first: it costs least).
    None otherwise."""
    n = p.size
    if per_point <= 0 or n % per_point or n == per_point:
        return None
    blocks = n // per_point
    theta = p.constants["theta_deg"].reshape(blocks, per_point)
    _, first, group = np.unique(theta[:, 0], return_index=True, return_inverse=True)
    if blocks < min_points * first.size:
        return None
    for name, v in p.constants.items():
        if name in ("local_tsr", "theta_deg"):
            continue
        w = v.reshape(v.shape[:-1] + (blocks, per_point))
        if not np.array_equal(w, np.broadcast_to(w[..., :1, :], w.shape)):
            return None
    a = p.airfoil_index.reshape(blocks, per_point)
    if not np.array_equal(a, np.broadcast_to(a[:1], a.shape)):
        return None
    if not np.array_equal(theta, theta[first][group]):
        return None
    return group.ravel(), first


def _table_grid(base: ElementProblem, points: int, kinks: bool) -> np.ndarray:
    """Angles phi (rad) for :func:`_tabulated_brackets`, one sorted row per element of
    ``base``: with ``kinks``, ``points`` even ones in [PHI_EPS, pi/2] and the angles
    where the element's angle of attack (phi - theta) meets a row of its airfoil table,
    padded at the end with repeats of pi/2; without, ``points`` angles in [PHI_EPS, pi/2]
    spaced as u ** :data:`TABLE_FEW_SPACING_POWER` for even u in [0, 1]."""
    if not kinks:
        u = np.linspace(0.0, 1.0, points) ** TABLE_FEW_SPACING_POWER
        spaced = PHI_EPS + (np.pi / 2 - PHI_EPS) * u
        return np.broadcast_to(spaced, (base.airfoil_index.size, points)).copy()
    even = np.linspace(PHI_EPS, np.pi / 2, points)
    bp = base.airfoils.breakpoints_deg()[np.asarray(base.airfoil_index, dtype=np.intp)]
    theta = base.constants["theta_deg"][:, None]
    kinks = np.radians(np.concatenate([bp - 360.0, bp, bp + 360.0], axis=1) + theta)
    kinks[~((kinks > PHI_EPS) & (kinks < np.pi / 2))] = np.nan  # also the nan padding
    width = int(np.isfinite(kinks).sum(axis=1).max())
    kinks = np.sort(kinks, axis=1)[:, :width]  # nan sorts last
    grid = np.sort(np.concatenate([np.broadcast_to(even, (bp.shape[0], even.size)), kinks],
                                  axis=1), axis=1)
    grid[np.isnan(grid)] = np.pi / 2
    return grid


def _tabulated_brackets(p: ElementProblem, per_point: int,
                        groups: tuple[np.ndarray, np.ndarray], found: np.ndarray,
                        lo: np.ndarray, hi: np.ndarray, r_lo: np.ndarray, r_hi: np.ndarray,
                        x3: np.ndarray, f3: np.ndarray) -> None:
    """Bracket the windmill roots of a problem in blocks of ``per_point`` elements,
    grouped by pitch (``groups``, from :func:`_block_groups`), from one table of the
    residual per element and pitch.

    Ning's residual is R = G(phi) - H(phi)/lambda_r with G and H independent of the local
    speed ratio (kernel.residual_parts). They are evaluated once per element and pitch on
    a grid of phi (:func:`_table_grid`). R has the sign of sin(beta - psi), with psi the angle
    of the vector (G, H) and beta = atan(lambda_r): where psi falls along the grid and
    stays above -pi/2, R rises through zero in (0, pi/2] exactly once on the grid, in the
    cell where psi passes beta, and the root is the one Ning's brackets give. One binary
    search finds that cell for every (point, element); the residual at its two ends and
    at the next grid point (for the root finder's first step, inverse quadratic) follows
    from the table with the same operations as kernel.residual_from, without evaluating
    the element again. From TABLE_MIN_POINTS points per pitch the cells are some 0.006
    rad wide against 0.14 rad for Ning's first bracket, and the airfoil table's kinks lie
    on their ends, so the root finder needs fewer steps. With fewer points per pitch the
    grid is TABLE_PHI_POINTS_FEW
    angles (cells of 0.009-0.075 rad, :data:`TABLE_FEW_SPACING_POWER`), which costs less
    than the bracket ends it replaces.

    Elements that this does not settle (a psi that turns back or reaches -pi/2, a
    residual that is not finite on the grid, lambda_r outside the table's range, ends
    whose signs do not hold a root) are left to Ning's brackets. Updates the arrays in
    place.
    """
    blocks = p.size // per_point
    group, first = groups
    rows = first.size * per_point  # one table row per element and pitch
    base = p.take((first[:, None] * per_point + np.arange(per_point)).ravel(),
                  residual_only=True)
    per_group = blocks / first.size
    many = per_group >= TABLE_MIN_POINTS
    grid = _table_grid(base, TABLE_PHI_POINTS if many else TABLE_PHI_POINTS_FEW, kinks=many)
    m = grid.shape[1]
    table = base.take(np.repeat(np.arange(rows), m), residual_only=True)
    flat = grid.ravel()
    with np.errstate(divide="ignore", invalid="ignore"):
        g, h = residual_parts(element_quantities(flat, table, reuse=True), flat, table)
    g, h = g.reshape(grid.shape), h.reshape(grid.shape)
    # R = G - H/lambda > 0 exactly where psi = atan2(H, G) lies in (beta - pi, beta),
    # beta = atan(lambda_r) in (0, pi/2) (R is |(G, H)| sin(beta - psi) / sin(beta)): where
    # psi falls along phi and stays above -pi/2, R rises through zero once, at psi = beta
    key = -np.arctan2(h, g)
    usable = np.all(np.isfinite(g) & np.isfinite(h) & (key < np.pi / 2), axis=1)
    usable &= np.all(np.diff(key, axis=1) >= 0, axis=1)
    if not usable.any():
        return
    key[~usable] = 0.0  # keeps the stacked keys sorted; those elements are not looked up
    shift = 8.0 * np.arange(rows)  # each row's keys lie in [-pi, pi/2)
    stacked = (key + shift[:, None]).ravel()
    # looked up element by element with the points in reverse: on a sweep of rising tip
    # speed ratio the keys then come sorted, and numpy's binary search starts from the
    # last one; then back to the problem's (point, element) order
    lam = p.local_tsr
    row = (group[:, None] * per_point + np.arange(per_point)).ravel()
    with np.errstate(invalid="ignore"):
        if first.size == 1:
            query = -np.arctan(lam.reshape(blocks, per_point).T[:, ::-1])
            query += shift[:, None]
            at = np.searchsorted(stacked, query.ravel(), side="right").reshape(query.shape)
            at = at[:, ::-1].T.ravel()
        else:
            at = np.searchsorted(stacked, shift[row] - np.arctan(lam), side="right")
    at -= 1  # the cell's lower end in the flattened table
    k = at - m * row  # and in its row
    with np.errstate(invalid="ignore"):
        ok = usable[row] & (k >= 0) & (k <= m - 2) & (lam > 0) & np.isfinite(lam)
    np.copyto(at, 1, where=~ok)  # any cell (not taken), so that its neighbours exist
    # R at the cell's ends and at the grid point beyond its upper end (the root finder's
    # third point: on the side of hi, whose point its first step replaces), as
    # residual_from has it
    ends = np.concatenate([at, at + 1, at + 2])
    f = g.ravel().take(ends, mode="clip")
    f -= h.ravel().take(ends, mode="clip") / np.tile(lam, 3)
    phi = grid.ravel().take(ends, mode="clip")
    n = lam.size
    hold = ok & (f[:n] <= 0) & (f[n:2 * n] >= 0) & (phi[n:2 * n] > phi[:n])
    last = k >= m - 2  # the row's last cell: no third point
    phi[2 * n:][last] = np.nan
    f[2 * n:][last] = np.nan
    for out, v in ((lo, phi[:n]), (hi, phi[n:2 * n]), (x3, phi[2 * n:]), (r_lo, f[:n]),
                   (r_hi, f[n:2 * n]), (f3, f[2 * n:]), (found, True)):
        np.copyto(out, v, where=hold)


def _windmill_brackets(p: ElementProblem, found: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                       r_lo: np.ndarray, r_hi: np.ndarray, x3: np.ndarray, f3: np.ndarray
                       ) -> np.ndarray:
    """Bracket the windmill root in (0, pi/2] in pieces, the tightest first.

    phi0 = atan((1 - 1/3)/lambda_r) (a = 1/3, a' = 0) and phi_u = atan(1/lambda_r) (a = 0,
    a' = 0) enclose every root with 0 <= a <= 1/3 and a' >= 0, the normal windmill state:
    that bracket is some 30 times narrower than (0, pi/2] and saves the root finder about
    two steps. Where the residual does not change sign there, its signs say where the
    root lies (R < 0 below a root, R > 0 above it): both negative, above phi_u, so
    [phi_u, pi/2] is tried first and then (0, phi0]; both positive (a heavily loaded
    element, a > 1/3), below phi0, so [phi_a, phi0] with phi_a = atan(0.2/lambda_r)
    (a = 0.8) is tried, then (0, phi_a], then [phi_u, pi/2]. Together the pieces are
    (0, pi/2], as Ning's bracket; where more than one holds a root, the one tried first
    gives it. For [phi_a, phi0], phi_u is kept in ``x3``, ``f3`` as a third point for
    the root finder's first step. The residual is evaluated at phi0 and phi_u for every
    element, and at the other ends only as needed. Returns the elements for which
    (0, pi/2] is decided (the others: a residual that is not finite at phi0 or phi_u,
    left to the plain bracket).
    """
    top = np.pi / 2 - 1e-9
    # the inflow angles (eq. 5.3, element.inflow_angle) of a = 1/3, 0 and 0.8 with a' = 0,
    # atan2(1 - a, lambda_r), with 1 - a written as the exact fractions 2/3, 1 and 0.2 (in
    # floats 1 - 1/3 is not 2/3): bracket ends, so a numerics choice, not a printed value
    phi0 = np.clip(np.arctan2(2.0 / 3.0, p.local_tsr), PHI_EPS + 1e-9, top)
    phi_u = np.clip(np.arctan2(1.0, p.local_tsr), PHI_EPS + 2e-9, top)
    r0, r_u = _residual_at_ends(p, None, phi0, phi_u)
    decided = np.isfinite(r0) & np.isfinite(r_u) & (phi_u > phi0)

    def take(cand: np.ndarray, a: np.ndarray, ra: np.ndarray, b: np.ndarray,
             rb: np.ndarray) -> np.ndarray:
        ok = _holds_root(ra, rb)
        idx = cand[ok]
        lo[idx], hi[idx], r_lo[idx], r_hi[idx] = a[ok], b[ok], ra[ok], rb[ok]
        found[idx] = True
        return ok

    def at(cand: np.ndarray, phi: np.ndarray | float) -> np.ndarray:
        phi = np.broadcast_to(np.asarray(phi, float), cand.shape).copy()
        return phi, residual(phi, p.take(cand, residual_only=True))

    cand = np.flatnonzero(decided)
    take(cand, phi0[cand], r0[cand], phi_u[cand], r_u[cand])
    rest = decided & ~found
    loaded = np.flatnonzero(rest & (r0 > 0) & (r_u > 0))  # the root lies below phi0
    if loaded.size:
        phi_a, r_a = at(loaded, np.clip(np.arctan2(0.2, p.local_tsr[loaded]), PHI_EPS + 5e-10,
                                        phi0[loaded] - 1e-9))
        ok = take(loaded, phi_a, r_a, phi0[loaded], r0[loaded])
        got = loaded[ok]
        x3[got], f3[got] = phi_u[got], r_u[got]
        below = ~ok & np.isfinite(r_a)
        if below.any():
            cand = loaded[below]
            phi_e, r_e = at(cand, PHI_EPS)
            take(cand, phi_e, r_e, phi_a[below], r_a[below])
    for piece in ("upper", "lower"):
        cand = np.flatnonzero(decided & ~found)
        if piece == "lower":  # not the loaded elements: (0, phi0] is already searched there
            cand = cand[~((r0[cand] > 0) & (r_u[cand] > 0))]
        if cand.size == 0:
            continue
        if piece == "upper":
            phi_t, r_t = at(cand, np.pi / 2)
            take(cand, phi_u[cand], r_u[cand], phi_t, r_t)
        else:
            phi_e, r_e = at(cand, PHI_EPS)
            take(cand, phi_e, r_e, phi0[cand], r0[cand])
    return decided


def _scan_windmill(p: ElementProblem, found: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                   r_lo: np.ndarray, r_hi: np.ndarray, points: int = 48) -> None:
    """Where the ends of (0, pi/2] have the same sign, look inside for a pair of roots.

    Both ends positive happens on lightly twisted, cambered sections without a
    high-induction correction: the residual dips below zero between two roots. The
    root at the larger phi (smaller a, the branch Swift's iteration converges to) is
    bracketed. Updates ``found``, ``lo``, ``hi`` and the residuals there in place.
    """
    todo = ~found
    if not todo.any():
        return
    sub = p.take(todo)
    grid = np.linspace(PHI_EPS, np.pi / 2, points)
    vals = np.array([residual(np.full(sub.size, g), sub) for g in grid])  # (points, m)
    change = _holds_root(vals[:-1], vals[1:])
    has = change.any(axis=0)
    if not has.any():
        return
    last = points - 2 - np.argmax(change[::-1], axis=0)  # the largest-phi sign change
    idx = np.flatnonzero(todo)[has]
    cols = np.flatnonzero(has)
    lo[idx] = grid[last[has]]
    hi[idx] = grid[last[has] + 1]
    r_lo[idx] = vals[last[has], cols]
    r_hi[idx] = vals[last[has] + 1, cols]
    found[idx] = True


def solve_fixed_point(p: ElementProblem, initial_a: float = 0.333, relaxation: float = 1.0,
                      max_iterations: int = 500, tolerance: float = 1e-10,
                      freeze: bool = True, keep_history: bool = False) -> ElementSolution:
    """Swift's iteration: a <- a + w (a_new(a) - a), likewise a', from a = ``initial_a``.

    a_new and a'_new are eqs. (5.8) and (7.1) of docs/theory.md with the refinements of its
    section 3 (Prandtl's losses, the high-induction branch).

    Parameters
    ----------
    p : ElementProblem
        The elements (one per operating point, blade section and sector).
    initial_a : float
        Axial induction a at the start (a' starts at 0).
    relaxation : float
        w: the share of each step taken (1: the plain iteration).
    max_iterations : int
        Most steps.
    tolerance : float
        An element has converged when |a - a_new| and |a' - a'_new| are below it; with
        ``freeze`` it then stops changing.
    freeze : bool
        Stop each element once it has converged (False: every element takes every step).
    keep_history : bool
        Record (a, a') before every step, as the workbook's unrolled iteration lays it out
        (use ``freeze=False`` for that).

    Returns
    -------
    ElementSolution
        The Table 2 state at the last (a, a'), converged flags, steps taken, Ning's
        residual at the final phi; method "fixed-point"; with ``keep_history`` the array
        (steps + 1, 2, N) of (a, a').
    """
    n = p.size
    a = np.full(n, float(initial_a))
    ap = np.zeros(n)
    active = np.ones(n, dtype=bool)
    iterations = np.zeros(n, dtype=int)
    history = [np.stack([a, ap])] if keep_history else None
    for _ in range(max_iterations):
        s = element_state(a, ap, p)
        err = np.maximum(np.abs(s.error), np.abs(s.error_prime))
        done = err < tolerance
        if freeze:
            active &= ~done
            if not active.any():
                break
        step = active if freeze else np.ones(n, dtype=bool)
        a = np.where(step, a + relaxation * (s.a_new - a), a)
        ap = np.where(step, ap + relaxation * (s.a_prime_new - ap), ap)
        iterations += step
        if keep_history:
            history.append(np.stack([a, ap]))
    state = element_state(a, ap, p)
    err = np.maximum(np.abs(state.error), np.abs(state.error_prime))
    converged = np.isfinite(err) & (err < tolerance)
    resid = residual(state.phi, p)
    return ElementSolution(state, converged, iterations, resid, "fixed-point",
                           np.stack(history) if keep_history else None)
