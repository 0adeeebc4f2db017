"""The element chain's partials in closed form (bem_sheet.hawt.fastchain) against the dual
evaluation (element_chain.element_chain) they replace where a case qualifies (docs/theory.md section 10).

Two independent evaluations of the same derivatives: hand-written partials in plain arrays,
and forward-mode dual numbers through the element equations (bem_sheet.hawt.element). Buhl's branch
a = (g1 - sqrt(g2)) / g3 loses digits where g3 -> 0 (its derivative by 1/g3^2); the fast
path differentiates the equal form (2Fk - 4/9) / (g1 + sqrt(g2)), and so does the
reference here (the dual path with element.buhl_induction's derivative taken from that
form), while a separate test checks both forms' derivatives against 60-digit arithmetic.
"""

from __future__ import annotations

import zlib
from dataclasses import replace
from decimal import Decimal, getcontext

import numpy as np
import pytest

from bem_sheet.hawt import element_chain as EC
from bem_sheet.hawt import fastchain, kernel
from bem_sheet.hawt import gradients as G
from bem_sheet.hawt.element import HIGH_INDUCTION, buhl_induction
from bem_sheet.hawt.gradient_polar import aspect_ratio_terms
from bem_sheet.hawt.problem import build_problem
from bem_sheet.inputs.case import load_case
from bem_sheet.numerics.dual import Dual

RTOL = 1e-12
#: Where k passes 1000 (deep in the turbulent-wake state: phi of 1e-3 rad, 1 - a of 1e-2),
#: dR/dphi is the difference of c/(1 - a) and s (d(1/(1-a))/dk) dk/dphi, each some 200 times
#: dR/dphi itself, and da/dk (of order k^-1.5 there) carries 3e-14 to 5e-13 relative
#: rounding in any double evaluation of Buhl's or Spera's branch (either form, against 60
#: digits): the two evaluations then agree to 2e-11 (measured 1.7e-11), not 1e-12.
RTOL_HEAVY = 3e-11
HEAVY_K = 1000.0


def points(case, tsr, pitch):
    tsr = np.asarray(tsr, float)
    V = np.full(tsr.size * len(pitch), 8.0)
    om = np.tile(tsr, len(pitch)) * V / case.rotor.tip_radius_m
    return V, om, np.repeat(np.asarray(pitch, float), tsr.size)


def element_census(case, V, om, pitch):
    """(elements past the high-induction branch point, elements with phi < 0, largest k)
    at the roots."""
    p = build_problem(case, V, om, pitch)
    _, phi = EC.solve_roots(case, p, case.blade.sections * case.sectors)
    k = kernel.element_quantities(phi, p)["k"]
    return (int((k > HIGH_INDUCTION[case.model.high_induction].branch_k).sum()),
            int((phi < 0).sum()), float(np.max(k)))


def both_paths(monkeypatch, case, V, om, pitch):
    """point_gradients by the fast path (checking that it ran for every block and the dual
    chain never) and by the dual path (Buhl's derivative in the stable form)."""
    calls = {"fast": 0, "none": 0, "dual": 0}
    fast_partials, chain = EC.fast_partials, EC.element_chain

    def counting_fast(*a, **k):
        got = fast_partials(*a, **k)
        calls["fast" if got is not None else "none"] += 1
        return got

    def counting_chain(*a, **k):
        calls["dual"] += 1
        return chain(*a, **k)

    monkeypatch.setattr(EC, "fast_partials", counting_fast)
    monkeypatch.setattr(EC, "element_chain", counting_chain)
    monkeypatch.setattr(G, "USE_FAST_CHAIN", True)
    fast = G.point_gradients(case, V, om, pitch)
    assert calls["fast"] >= 1 and calls["none"] == 0 and calls["dual"] == 0
    monkeypatch.setattr(G, "USE_FAST_CHAIN", False)
    dual = G.point_gradients(case, V, om, pitch)
    assert calls["dual"] >= 1
    return fast, dual


def assert_same(fast, dual, rtol=RTOL):
    for o in dual.values:
        np.testing.assert_array_equal(fast.values[o], dual.values[o])  # the solver's loads
    assert fast.notes == dual.notes
    np.testing.assert_array_equal(fast.converged, dual.converged)
    assert fast.chain_mismatch < 1e-12 and dual.chain_mismatch < 1e-12
    n = 0
    for o, per in dual.gradients.items():
        assert per.keys() == fast.gradients[o].keys()
        for v, ref in per.items():
            got = fast.gradients[o][v]
            assert got.shape == ref.shape
            scale = float(np.max(np.abs(ref)))
            err = float(np.max(np.abs(got - ref)))
            assert err <= rtol * scale, (o, v, err, scale)
            n += 1
    assert n == 6 * 12 + 2 * 3


CASES = [  # (case, overrides, tip speed ratios, pitch angles)
    ("nrel5mw_flat", {}, [2.0, 4.0, 7.5, 10.0, 13.0, 18.0], [-10.0, 0.0, 5.0]),
    ("nrel5mw_flat", {"high_induction": "glauert"}, [2.0, 7.5, 13.0, 18.0], [-10.0, 0.0]),
    ("nrel5mw_flat", {"high_induction": "spera"}, [2.0, 7.5, 13.0, 18.0], [-10.0, 0.0]),
    ("nrel5mw_flat", {"high_induction": "none"}, [2.0, 7.5, 13.0, 18.0], [-10.0, 0.0]),
    ("nrel5mw_flat", {"hub_loss": False}, [4.0, 7.5, 13.0], [-10.0, 0.0]),
    ("nrel5mw_flat", {"tip_loss": False, "hub_loss": False}, [4.0, 7.5, 13.0], [0.0]),
    ("nrel5mw_flat", {"tangential_induction": False}, [4.0, 7.5, 13.0], [-10.0, 0.0]),
    ("nrel5mw", {}, [4.0, 7.5, 13.0], [-10.0, 0.0]),  # coned and tilted: 4 sectors
    ("swift_example1_refined", {}, [3.0, 6.0, 9.0], [-10.0, 0.0]),  # nominal airfoil
    # propeller-brake elements (phi < 0) with each high-induction model
    ("swift_example1", {}, [3.0, 6.0, 9.0], [-20.0, -10.0, 0.0]),
    ("swift_example1", {"tip_loss": True, "high_induction": "buhl"}, [6.0, 9.0, 12.0, 15.0],
     [-20.0, -10.0, 0.0]),
    ("swift_example1", {"tip_loss": True, "high_induction": "glauert"}, [6.0, 9.0, 12.0, 15.0],
     [-20.0, -10.0, 0.0]),
    ("swift_example1", {"tip_loss": True, "high_induction": "spera"}, [6.0, 9.0, 12.0, 15.0],
     [-20.0, -10.0, 0.0]),
]


@pytest.mark.parametrize(("name", "overrides", "tsr", "pitch"), CASES)
def test_fast_chain_equals_the_dual_chain(monkeypatch, name, overrides, tsr, pitch):
    case = load_case(name).with_overrides(**overrides) if overrides else load_case(name)
    V, om, pit = points(case, tsr, pitch)
    assert fastchain.qualifies(case, ["phi", "sigma", "theta", "lam", "F"],
                               aspect_ratio_terms(case))
    branch, brake, k_max = element_census(case, V, om, pit)
    if case.model.high_induction != "none":
        assert branch > 0  # elements past the high-induction branch point are covered
    if name == "swift_example1":
        assert brake > 0  # and propeller-brake elements
    fast, dual = both_paths(monkeypatch, case, V, om, pit)
    assert_same(fast, dual, RTOL_HEAVY if k_max > HEAVY_K else RTOL)


def test_the_benchmark_sweep_by_both_paths(monkeypatch):
    """The 1000-point sweep of benchmarks/bench_gradients.py, thinned to 200 points."""
    case = load_case("nrel5mw_flat")
    V, om, pit = points(case, np.linspace(3.0, 14.0, 200), [0.0])
    fast, dual = both_paths(monkeypatch, case, V, om, pit)
    assert_same(fast, dual)


@pytest.mark.parametrize("overrides", [{"stall_delay": "snel"}, {"skew_correction": "pitt-peters"},
                                       {"stall_delay": "du-selig"}])
def test_models_the_closed_form_does_not_cover_use_the_dual_chain(monkeypatch, overrides):
    case = load_case("nrel5mw").with_overrides(yaw_deg=10.0, **overrides)
    calls = {"dual": 0}
    chain = EC.element_chain

    def counting_chain(*a, **k):
        calls["dual"] += 1
        return chain(*a, **k)

    monkeypatch.setattr(EC, "element_chain", counting_chain)
    monkeypatch.setattr(EC, "fast_partials", lambda *a: pytest.fail("fast path used"))
    G.point_gradients(case, *points(case, [7.5], [0.0]))
    assert calls["dual"] == 1


def test_the_blades_own_aspect_ratio_uses_the_dual_chain():
    case = load_case("swift_example1").with_overrides(post_stall="viterna", tip_loss=True)
    ar = aspect_ratio_terms(case)
    assert ar is not None
    assert not fastchain.qualifies(case, ["phi", "sigma", "theta", "lam", "F"], ar)


def test_an_edge_of_buhl_falls_back_to_the_dual_chain(monkeypatch):
    """Where _branch declines (Buhl's degenerate or clipped root), the block is evaluated on
    duals: the result is then the dual path's own."""
    case = load_case("nrel5mw_flat")
    V, om, pit = points(case, [4.0, 7.5, 13.0], [0.0])
    monkeypatch.setattr(G, "USE_FAST_CHAIN", False)
    dual = G.point_gradients(case, V, om, pit)
    monkeypatch.setattr(G, "USE_FAST_CHAIN", True)
    monkeypatch.setattr(fastchain, "_branch", lambda *a: None)
    fell_back = G.point_gradients(case, V, om, pit)
    for o, per in dual.gradients.items():
        for v, ref in per.items():
            np.testing.assert_array_equal(fell_back.gradients[o][v], ref)
    # and _branch does decline there
    assert fastchain._branch("buhl", np.array([(25.0 / 9.0 - 1.6) / 1.6]), np.array([0.8])) is None
    assert fastchain._branch("buhl", np.array([0.7]), np.array([1e-3])) is None


def _buhl_hp(k: Decimal, F: Decimal) -> Decimal:
    u = 2 * F * k
    g1 = u - (Decimal(10) / 9 - F)
    g2 = u - F * (Decimal(4) / 3 - F)
    g3 = u - (Decimal(25) / 9 - 2 * F)
    return (g1 - g2.sqrt()) / g3


@pytest.mark.parametrize("g3", [6.8e-5, 1e-3, 0.1, 1.0, -0.05])
def test_buhl_derivative_against_60_digit_arithmetic(g3):
    """a_k and a_F of Buhl's branch against central differences (h = 1e-25) in 60 digits,
    at F = 0.8156 and the k that puts g3 = 2Fk - (25/9 - 2F) at the value given (6.8e-5:
    an element of the benchmark's sweep)."""
    getcontext().prec = 60
    F = 0.8156189661626141
    k = (g3 + 25.0 / 9.0 - 2.0 * F) / (2.0 * F)
    a, a_k, a_F = fastchain._branch("buhl", np.array([k]), np.array([F]))
    h = Decimal("1e-25")
    kd, Fd = Decimal(k), Decimal(F)
    ref_k = float((_buhl_hp(kd + h, Fd) - _buhl_hp(kd - h, Fd)) / (2 * h))
    ref_F = float((_buhl_hp(kd, Fd + h) - _buhl_hp(kd, Fd - h)) / (2 * h))
    assert a[0] == buhl_induction(np.array([k]), np.array([F]))[0]  # the solver's value
    assert abs(a_k[0] - ref_k) <= 1e-12 * abs(ref_k)
    assert abs(a_F[0] - ref_F) <= 1e-12 * max(abs(ref_F), abs(ref_k))
    # the dual path's (element.buhl_induction on duals: the stable form) is as exact
    kk = Dual(np.array([k]), np.array([[1.0], [0.0]]))
    FF = Dual(np.array([F]), np.array([[0.0], [1.0]]))
    st = buhl_induction(kk, FF)
    assert st.v[0] == a[0]  # the value is the solver's
    assert abs(st.d[0][0] - ref_k) <= 1e-12 * abs(ref_k)
    assert abs(st.d[1][0] - ref_F) <= 1e-12 * max(abs(ref_F), abs(ref_k))


def test_buhl_first_form_loses_digits_near_its_degenerate_point():
    """Why buhl_induction takes the stable form on duals: (g1 - sqrt(g2)) / g3 itself gives
    a_k wrong in the 7th digit at g3 = 6.8e-5 (a root of the benchmark's sweep)."""
    getcontext().prec = 60
    F = 0.8156189661626141
    k = 0.702906727444604
    h = Decimal("1e-25")
    ref_k = float((_buhl_hp(Decimal(k) + h, Decimal(F)) - _buhl_hp(Decimal(k) - h, Decimal(F)))
                  / (2 * h))
    kk = Dual(np.array([k]), np.array([[1.0], [0.0]]))
    FF = Dual(np.array([F]), np.array([[0.0], [1.0]]))
    with np.errstate(all="ignore"):
        fk2 = 2.0 * FF * kk  # the first form, (g1 - sqrt(g2)) / g3, on duals
        first = ((fk2 - (10.0 / 9.0 - FF)) - np.sqrt(fk2 - FF * (4.0 / 3.0 - FF))) \
            / (fk2 - (25.0 / 9.0 - 2.0 * FF))
    assert abs(first.d[0][0] - ref_k) > 1e-9 * abs(ref_k)
    assert abs(fastchain._branch("buhl", np.array([k]), np.array([F]))[1][0] - ref_k) \
        <= 1e-12 * abs(ref_k)


# --------------------------------------------------------------------------- randomised
#: Every switch the closed form covers: (tip loss, hub loss, tangential induction,
#: high-induction model), on a keyed full-circle table (nrel5mw_flat) and on the nominal
#: airfoil (swift_example1, its polar by the forward-mode lookup).
SWITCHES = [(tip, hub, tang, hi) for tip in (False, True) for hub in (False, True)
            for tang in (False, True) for hi in fastchain.MODELS]
#: At random points (not roots) a derivative's terms may cancel to a small part of their
#: size, and the two evaluations' last-bit differences (sin phi by tan(phi/2) or by np.sin)
#: show at that scale: measured up to 3.4e-11 of each element's largest derivative over
#: 1920 random blocks. A change to either side that changes the derivative shows at 1e-4
#: and above.
RTOL_RANDOM = 1e-10


def _random_block(case, rng, n_points):
    """A block of random operating points and random inflow angles (not roots: the partials
    of R and of the loads are defined at any phi), away from phi = 0, pi/2 and from
    k' = 1 and k = -1, where R or the loads have poles."""
    V = rng.uniform(3.0, 16.0, n_points)
    om = rng.uniform(2.0, 18.0, n_points) * V / case.rotor.tip_radius_m
    pitch = rng.uniform(-15.0, 10.0, n_points)
    p = build_problem(case, V, om, pitch)
    phi = rng.uniform(0.03, 1.45, p.size) * np.where(rng.random(p.size) < 0.15, -0.4, 1.0)
    q = kernel.element_quantities(phi, p)
    keep = (np.abs(1.0 - q["kp"]) > 0.05) & (np.abs(1.0 + q["k"]) > 0.05) & (q["k"] < HEAVY_K)
    return p, phi, keep


def _compare_partials(fast, dual, keep, what):
    names = ("R_d", "T_n", "T_d", "Q_n", "Q_d", "dF/dr", "dF/dR", "dF/dR_hub")
    got = [*fast[:5], *fast[5]]
    ref = [*dual[:5], *dual[5]]
    # the loads' own scale q sqrt(C_L^2 + C_D^2) = |(T_n, Q_n)|: C_in-plane (or C_N) is a
    # difference that may cancel, and the two evaluations' sin phi differ in the last bits
    load_scale = np.hypot(np.asarray(dual[1])[keep], np.asarray(dual[3])[keep])
    for name, g, r in zip(names, got, ref, strict=True):
        g, r = np.asarray(g)[..., keep], np.asarray(r)[..., keep]
        assert g.shape == r.shape, (what, name)
        # each element against its own scale along the rows (a derivative row's entries
        # differ by orders of magnitude between elements)
        scale = np.max(np.abs(r), axis=0) if r.ndim > 1 else np.abs(r)
        if name in ("T_n", "Q_n"):
            scale = load_scale
        err = np.abs(g - r)
        bad = err > RTOL_RANDOM * np.maximum(scale, 1e-300) + 1e-300
        assert not bad.any(), (what, name, float(np.max(err / np.maximum(scale, 1e-300))))


@pytest.mark.parametrize("case_name", ["nrel5mw_flat", "swift_example1"])
@pytest.mark.parametrize(("tip", "hub", "tang", "hi"), SWITCHES)
def test_closed_form_equals_forward_mode_at_random_points(case_name, tip, hub, tang, hi):
    """fastchain's partials against element_chain's forward-mode ones (the element
    equations differentiated through their one definition) at random points under every
    switch: a change to either side that makes them differ fails here."""
    base = load_case(case_name)
    if base.rotor.hub_radius_m == 0:  # a hub inside the first element, for the hub loss
        base = replace(base, rotor=replace(base.rotor, hub_radius_m=0.5 * base.blade.r_m[0]))
    case = base.with_overrides(tip_loss=tip, hub_loss=hub, tangential_induction=tang,
                               high_induction=hi)
    rng = np.random.default_rng(zlib.crc32(repr((case_name, tip, hub, tang, hi)).encode()))
    seeds = EC.element_seeds(case)
    assert fastchain.qualifies(case, list(seeds.names), seeds.ar_terms)
    rho = case.operating.air_density_kg_m3
    covered = 0
    with np.errstate(all="ignore"):
        for _ in range(3):
            p, phi, keep = _random_block(case, rng, 40)
            flags = {"node": False, "clamped": False, "branch": False, "unconverged": False}
            fast = EC.fast_partials(p, phi, rho, dict(flags))
            if fast is None:  # an edge of Buhl's branch: left to the forward-mode path
                continue
            fast = tuple(np.array(a) for a in fast[:5]) + (tuple(np.array(d) for d in fast[5]),)
            dual = EC.dual_partials(seeds, p, phi, 40, rho, dict(flags))
            _compare_partials(fast, dual, keep, (case_name, tip, hub, tang, hi))
            covered += int(keep.sum())
            if hi != "none":  # the branch itself is exercised
                k = kernel.element_quantities(phi, p)["k"]
                assert np.any((k > HIGH_INDUCTION[hi].branch_k) & keep & (phi > 0))
            assert np.any((phi < 0) & keep)  # and the propeller brake
    assert covered > 1000
