"""Flow curvature: the virtual camber and virtual incidence of a blade on a circular path
(Migliore, Wolfe & Fanucci 1980, "Flow curvature effects on Darrieus turbine blade
aerodynamics", J. Energy 4(2) 49-55; docs/theory.md section 8.4).

A blade section of chord c whose chord is tangent, at the mount point x_p c behind the
leading edge, to its circle of radius R sits in curved relative flow. Migliore et al. map
the curvilinear flow conformally onto a rectilinear one: the symmetric section becomes a
cambered section whose camber line is the circle's arc over the chord, at an incidence
that depends on the mount point. To first order in c/R:

    virtual camber     f / c = c / (8 R)            (the arc's sagitta over c)      (C1)
    virtual incidence  alpha_vi = (1/2 - x_p) c / R (rad; the virtual chord's angle
                       to the geometric chord, zero for a mid-chord mount)           (C2)

and by thin-airfoil theory the camber shifts the zero-lift angle by -2 f/c, so the section
lifts as the symmetric one at alpha + alpha_vi + c/(4R) (C3), alpha the flow angle at the
mount point. The engine already evaluates the flow at the quarter chord, whose angle from
the mount point's is the virtual pitch (1/4 - x_p) c/R (CACTUS's blade mount; the exact
kinematic form in dmst, D1'); so the lookup angle is shifted by the remainder,

    delta_alpha = alpha_vi + c/(4R) - (1/4 - x_p) c/R = c / (2R)                       (C4)

(the flow angle at the three-quarter chord, the classical result for a linear variation
of the incidence along the chord). The shift is toward positive alpha in the blade's
frame (flow onto the outer face): it raises the upwind lift and lowers the downwind one.
"""

from __future__ import annotations

FLOW_CURVATURE = ("none", "migliore")


def virtual_camber(chord_over_radius: float) -> float:
    """C1: f/c = (c/R) / 8."""
    return chord_over_radius / 8.0


def virtual_incidence(chord_over_radius: float, mount_fraction: float) -> float:
    """C2: alpha_vi = (1/2 - x_p) c/R (rad)."""
    return (0.5 - mount_fraction) * chord_over_radius


def _lookup_shift_formula(chord_over_radius: str, mount_fraction: str) -> str:
    cr, xp = f"({chord_over_radius})", mount_fraction
    return f"(0.5-{xp})*{cr}+2*({cr}/8)-(0.25-{xp})*{cr}"


def lookup_shift(chord_over_radius, mount_fraction: float):
    """C4: the shift (rad) of the polar lookup angle beyond the quarter-chord flow angle:
    alpha_vi + 2 f/c - (1/4 - x_p) c/R (= c / 2R), of C1 and C2 in their order of
    operations. ``formula(chord_over_radius, mount_fraction)`` is its spreadsheet text (the
    VAWT DMST sheet's lookup shift), the same operations on the cells."""
    return (virtual_incidence(chord_over_radius, mount_fraction)
            + 2.0 * virtual_camber(chord_over_radius)
            - (0.25 - mount_fraction) * chord_over_radius)


lookup_shift.formula = _lookup_shift_formula  # type: ignore[attr-defined]
lookup_shift.equation = "section 8.4, C4"  # type: ignore[attr-defined]


__all__ = ["FLOW_CURVATURE", "lookup_shift", "virtual_camber", "virtual_incidence"]
