"""windIO turbine ontology files (YAML) as bem_sheet cases, versions 1 and 2.

Parsed with PyYAML's ``safe_load`` (plain data only: nothing in the file is ever run).
The version is the file's ``windIO_version`` ("2..." is version 2) or, without one, the
blade's shape key: ``outer_shape_bem`` is version 1, ``outer_shape`` version 2.

What is read (windIO documentation, IEAWindTask37/windIO):

* ``assembly.number_of_blades``, ``assembly.hub_height`` (m), ``components.hub.diameter``
  (m; the hub radius is half of it), ``components.hub.cone_angle`` and the shaft uptilt
  (``components.nacelle.drivetrain.uptilt`` in v1, ``components.drivetrain.outer_shape.uptilt``
  or ``outer_shape_bem.uptilt`` in v2): radians in v1, degrees in v2. windIO's cone and
  uptilt are CCBlade's precone and tilt (positive for an upwind rotor).
* The blade (``outer_shape_bem`` in v1, ``outer_shape`` in v2): ``chord`` (m), ``twist``
  (rad in v1, deg in v2) and the ``reference_axis`` x (prebend, the same sign as AeroDyn's
  BlCrvAC), y (presweep) and z (m along the blade from the root), each a ``grid`` of
  non-dimensional span 0..1 with ``values``. The stations are the chord grid; every other
  quantity is interpolated linearly onto it; r = R_hub + z. Grid points at the root and at
  the tip are the integration's end points (zero load, as for a deck) and are left out.
* Airfoils: positions ``airfoil_position.grid`` / ``labels`` (v1) or
  ``outer_shape.airfoils[].spanwise_position`` / ``name`` (v2); polars from the top-level
  ``airfoils[].polars[0]``: ``c_l``, ``c_d`` on angle grids in radians (v1) or
  ``re_sets[0].cl``, ``cd`` in degrees (v2). The v1 files round +-pi to +-3.14 or 3.141:
  an end within 0.01 rad of +-pi is taken as +-180 deg (windIO's own v1-to-v2 converter
  does the same).

Spanwise polar assignment (``polar_rule``): ``"thickness"`` (default, as WISDEM builds
the AeroDyn polars of a windIO turbine) interpolates the labelled airfoils' relative
thickness along the span with PCHIP, then blends the two airfoils whose thicknesses
bracket the station's linearly in thickness; ``"span-linear"`` blends the two labelled
airfoils around a station linearly in span position; ``"nearest"`` takes the nearest
labelled airfoil. Blends are coefficient by coefficient on the union of the angle grids.
tests/test_windio.py measures what the rule changes against the AeroDyn deck of the same
turbine. windIO holds no BEM switches: the case gets AeroDyn's (tip and hub
loss, tangential induction, Buhl, no post-stall, trapezoid integration). Shear from
``environment.shear_exp`` is not applied (the deck's AeroDyn has none either).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.airfoil import Polar
from .fileio import read_text
from .limits import MAX_STATIONS, MAX_WINDIO_BYTES, load_yaml
from .openfast import Deck
from .validate import Origin, validate_polar

POLAR_RULES = ("thickness", "span-linear", "nearest")
#: Wind speed (m/s) of a windIO file loaded on its own (windIO holds no operating point).
WINDIO_WIND_SPEED_M_S = 8.0
#: Tip speed ratio of that operating point when the file's control gives none.
WINDIO_DEFAULT_TSR = 7.0
#: Largest control.torque.tsr read (the case files' largest tip speed ratio).
MAX_WINDIO_TSR = 200.0


def is_windio_file(path: Path) -> bool:
    return path.suffix.lower() in (".yaml", ".yml")


def _load_yaml(path: Path) -> dict[str, Any]:
    size = path.stat().st_size if path.is_file() else 0
    if size > MAX_WINDIO_BYTES:
        raise InputError(f"the windIO file is {size:,} bytes; at most {MAX_WINDIO_BYTES:,} are "
                         "read", source=path, show_value=False)
    data = load_yaml(read_text(path, "the windIO file"), path)
    _check_expanded_size(data, path)
    if not isinstance(data, dict) or "components" not in data or "assembly" not in data:
        raise InputError("not a windIO turbine file (it needs 'assembly' and 'components')",
                         source=path, show_value=False)
    return data


#: Most values (scalars and containers, counted with every alias expanded) a windIO file may
#: hold: YAML aliases share one object, so a few lines can stand for billions of values.
MAX_YAML_VALUES = 2_000_000


def _check_expanded_size(data: Any, path: Path) -> None:
    count = 0
    stack = [data]
    while stack:
        node = stack.pop()
        count += 1
        if count > MAX_YAML_VALUES:
            raise InputError(f"holds more than {MAX_YAML_VALUES:,} values once its aliases are "
                             "expanded (an alias bomb?); refused", source=path, show_value=False)
        if isinstance(node, dict):
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)


def _get(d: Any, keys: str, path: Path, *, default: Any = ..., kind: type | None = None) -> Any:
    cur = d
    for k in keys.split("."):
        if not isinstance(cur, dict) or k not in cur:
            if default is not ...:
                return default
            raise InputError("missing key", source=path, key=keys)
        cur = cur[k]
    if kind is float:
        if cur is None and default is None:
            return None
        if isinstance(cur, bool) or not isinstance(cur, (int, float)) or not math.isfinite(cur):
            raise InputError("must be a finite number", source=path, key=keys, value=cur)
        return float(cur)
    return cur


def _series(d: Any, keys: str, path: Path, label: str | None = None, *, unit_grid: bool = False
            ) -> tuple[np.ndarray, np.ndarray]:
    """A windIO ``{grid, values}`` pair at ``keys`` under ``d``, checked: equal lengths >= 2,
    finite, grid rising (and, ``unit_grid``, within [0, 1]: a position along the blade).
    ``label`` names it in messages (default ``keys``)."""
    label = label or keys
    node = _get(d, keys, path, default=None)
    if not isinstance(node, dict) or "grid" not in node or "values" not in node:
        raise InputError("missing, or without 'grid' and 'values'", source=path, key=label,
                         show_value=False)
    try:
        grid = np.asarray(node["grid"], dtype=float)
        values = np.asarray(node["values"], dtype=float)
    except (TypeError, ValueError):
        raise InputError("grid and values must be lists of numbers", source=path, key=label,
                         show_value=False) from None
    if grid.ndim != 1 or grid.shape != values.shape or grid.size < 2:
        raise InputError("grid and values must be lists of the same length (at least 2)",
                         source=path, key=label, show_value=False)
    if not (np.all(np.isfinite(grid)) and np.all(np.isfinite(values))):
        bad = values[~np.isfinite(values)] if np.all(np.isfinite(grid)) else grid
        raise InputError("not a finite number", source=path, key=label,
                         value=str(bad[~np.isfinite(bad)][0]))
    if np.any(np.diff(grid) <= 0):
        raise InputError("the grid must increase", source=path, key=f"{label}.grid",
                         show_value=False)
    if unit_grid and (grid[0] < 0.0 or grid[-1] > 1.0):
        j = 0 if grid[0] < 0.0 else grid.size - 1
        raise InputError("must be in [0, 1] (a fraction of the blade's length)", source=path,
                         key=f"{label}.grid[{j}]", value=float(grid[j]))
    if grid.size > MAX_STATIONS:
        raise InputError(f"holds {grid.size:,} grid points; at most {MAX_STATIONS} are read",
                         source=path, key=f"{label}.grid", show_value=False)
    return grid, values


def read_windio(path: Path, *, polar_rule: str = "thickness") -> tuple[Deck, str]:
    """Read a windIO turbine file (v1 or v2) into the parts of a case and its title.

    Parameters
    ----------
    path:
        The windIO turbine YAML.
    polar_rule:
        How the stations get their polars (:data:`POLAR_RULES`): blended by relative
        thickness, or the nearest / the inboard named airfoil.

    Returns
    -------
    (Deck, str)
        The rotor (radii in m, precone and tilt in deg), the blade's stations, the model
        switches and the operating point (WINDIO_WIND_SPEED_M_S at the file's control TSR);
        and the file's name.
    """
    path = Path(path)
    if polar_rule not in POLAR_RULES:
        raise InputError(f"must be one of: {', '.join(POLAR_RULES)}", key="blade.polar_rule",
                         value=polar_rule)
    d = _load_yaml(path)
    blade = _get(d, "components.blade", path)
    version_text = str(d.get("windIO_version", ""))
    v2 = version_text.startswith("2") or (not version_text and "outer_shape" in blade
                                          and "outer_shape_bem" not in blade)
    shape_key = "outer_shape" if v2 else "outer_shape_bem"
    shape = _get(blade, shape_key, path, default=None)
    if not isinstance(shape, dict):
        raise InputError(f"missing the blade's {shape_key} (windIO v{2 if v2 else 1})",
                         source=path, key=f"components.blade.{shape_key}")
    where = f"components.blade.{shape_key}"

    blades = _get(d, "assembly.number_of_blades", path)
    if isinstance(blades, bool) or not isinstance(blades, int) or not 1 <= blades <= 20:
        raise InputError("must be a whole number in [1, 20]", source=path,
                         key="assembly.number_of_blades", value=blades)
    diameter = _get(d, "components.hub.diameter", path, kind=float)
    if not diameter >= 0.0:
        raise InputError("must be a number >= 0 (m)", source=path, key="components.hub.diameter",
                         value=diameter)
    hub = 0.5 * diameter
    cone, tilt = _cone_and_tilt(d, path, v2)
    st = _stations(shape, blade, path, where, v2, hub)
    inside = st["inside"]
    polars = _airfoil_polars(d, path, v2)
    pos, names = _airfoil_positions(shape, path, where, v2, polars)
    if polar_rule == "thickness":
        station_polars = _by_thickness(st["grid"][inside], pos, names, d, polars, path)
    else:
        station_polars = [_assign(s, pos, names, polars, polar_rule) for s in st["grid"][inside]]

    rho = _get(d, "environment.air_density", path, default=1.225, kind=float)
    if not rho > 0:
        raise InputError("must be a number > 0 (kg/m^3)", source=path,
                         key="environment.air_density", value=rho)
    tsr = _get(d, "control.torque.tsr", path, default=WINDIO_DEFAULT_TSR, kind=float)
    if not 0 < tsr <= MAX_WINDIO_TSR:
        raise InputError(f"must be a number in (0, {MAX_WINDIO_TSR:g}]", source=path,
                         key="control.torque.tsr", value=tsr)
    tip = st["tip"]
    rotor = {"blades": blades, "tip_radius_m": tip, "hub_radius_m": hub, "precone_deg": cone,
             "tilt_deg": tilt}
    hub_height = _get(d, "assembly.hub_height", path, default=None, kind=float)
    if hub_height is not None and not hub_height > 0:
        raise InputError("must be a number > 0 (m)", source=path, key="assembly.hub_height",
                         value=hub_height)
    if hub_height is not None:
        rotor["hub_height_m"] = hub_height
    axis = st["axis"]
    parts = {
        "r_m": st["r"][inside], "chord_m": st["chord"][inside], "twist_deg": st["twist"][inside],
        "prebend_m": axis["x"][inside], "presweep_m": axis["y"][inside],
        "prebend_tip_m": float(axis["x"][-1]), "presweep_tip_m": float(axis["y"][-1]),
        "polars": station_polars, "source": str(path),
        "origin": _origin(path, where, np.flatnonzero(inside)),
    }
    model = {"tip_loss": True, "hub_loss": hub > 0, "tangential_induction": True,
             "high_induction": "buhl", "post_stall": "none", "integration": "trapezoid"}
    operating = {"air_density_kg_m3": rho, "wind_speed_m_s": WINDIO_WIND_SPEED_M_S,
                 "omega_rad_s": tsr * WINDIO_WIND_SPEED_M_S / tip}
    notes = [f"{path.name}: windIO v{2 if v2 else 1}; polars assigned along the span by the "
             f"'{polar_rule}' rule"]
    title = str(d.get("name", path.stem))
    return Deck(rotor, parts, model, operating, notes), title


def _angle_deg(v2: bool, x: Any) -> Any:
    """A windIO angle in deg: v2 writes degrees, v1 radians."""
    return np.asarray(x, float) if v2 else np.degrees(x)


def _cone_and_tilt(d: Any, path: Path, v2: bool) -> tuple[float, float]:
    """The hub's cone angle and the shaft's uptilt (deg), each within +-45 deg."""
    unit = "deg" if v2 else "rad"
    limit = 45.0 if v2 else math.radians(45.0)
    cone_raw = _get(d, "components.hub.cone_angle", path, default=0.0, kind=float)
    if not abs(cone_raw) <= limit:
        raise InputError(f"must be in [-{limit:.6g}, {limit:.6g}] {unit} (+-45 deg)",
                         source=path, key="components.hub.cone_angle", value=cone_raw)
    tilt_key = "components.nacelle.drivetrain.uptilt"
    if v2:
        tilt_key = "components.drivetrain.outer_shape.uptilt"
        tilt_raw = _get(d, tilt_key, path, default=None)
        if tilt_raw is None:
            tilt_key = "components.drivetrain.outer_shape_bem.uptilt"
            tilt_raw = _get(d, tilt_key, path, default=0.0)
    else:
        tilt_raw = _get(d, tilt_key, path, default=0.0)
    if isinstance(tilt_raw, bool) or not isinstance(tilt_raw, (int, float)) \
            or not abs(tilt_raw) <= limit:
        raise InputError(f"must be a number in [-{limit:.6g}, {limit:.6g}] {unit} (+-45 deg)",
                         source=path, key=tilt_key, value=tilt_raw)
    return float(_angle_deg(v2, cone_raw)), float(_angle_deg(v2, float(tilt_raw)))


def _stations(shape: dict[str, Any], blade: dict[str, Any], path: Path, where: str, v2: bool,
              hub: float) -> dict[str, Any]:
    """The chord grid's stations: grid (fraction of the blade), chord (m), twist (deg), the
    reference axis x, y, z (m) on the grid, r = hub + z (m), the tip radius (m) and the mask
    of the stations strictly between root and tip."""
    grid, chord = _series(shape, "chord", path, f"{where}.chord", unit_grid=True)
    tg, tv = _series(shape, "twist", path, f"{where}.twist", unit_grid=True)
    turn, unit = (180.0, "deg") if v2 else (math.pi, "rad")
    if np.any(np.abs(tv) > turn):
        j = int(np.flatnonzero(np.abs(tv) > turn)[0])
        raise InputError(f"the twist must be in [-{turn:.6g}, {turn:.6g}] {unit}", source=path,
                         key=f"{where}.twist.values[{j}]", value=float(tv[j]))
    ref = shape.get("reference_axis", blade.get("reference_axis"))
    if ref is None:
        raise InputError("missing the reference_axis", source=path, key=f"{where}.reference_axis")
    axis = {}
    for c in ("x", "y", "z"):
        g, v = _series(ref, c, path, f"{where}.reference_axis.{c}", unit_grid=True)
        axis[c] = np.interp(grid, g, v)
    twist = np.interp(grid, tg, _angle_deg(v2, tv))
    r = hub + axis["z"]
    tip = float(hub + axis["z"][-1])
    if not tip > hub:
        raise InputError("the reference axis z must reach beyond the hub", source=path,
                         key=f"{where}.reference_axis.z", show_value=False)
    inside = (r > hub) & (r < tip)
    if inside.sum() < 2:
        raise InputError("fewer than two chord grid points lie between root and tip",
                         source=path, key=f"{where}.chord", show_value=False)
    if np.any(chord[inside] <= 0):
        raise InputError("chords must be > 0", source=path, key=f"{where}.chord",
                         value=float(chord[inside][chord[inside] <= 0][0]))
    return {"grid": grid, "chord": chord, "twist": twist, "axis": axis, "r": r, "tip": tip,
            "inside": inside}


def _airfoil_positions(shape: dict[str, Any], path: Path, where: str, v2: bool,
                       polars: dict[str, Any]) -> tuple[np.ndarray, list[str]]:
    """The spanwise positions (fractions of the blade, not decreasing) of the named airfoils
    and their names, each one of the file's ``polars``."""
    if v2:
        entries = _get(shape, "airfoils", path)
        if not isinstance(entries, list) or len(entries) < 1:
            raise InputError("must be a list of {name, spanwise_position}", source=path,
                             key=f"{where}.airfoils", show_value=False)
        positions = [(_get(e, "spanwise_position", path, kind=float), _get(e, "name", path))
                     for e in entries]
        pos_key = f"{where}.airfoils"
    else:
        ag = _get(shape, "airfoil_position.grid", path)
        labels = _get(shape, "airfoil_position.labels", path)
        if not isinstance(ag, list) or not isinstance(labels, list) or len(ag) != len(labels):
            raise InputError("grid and labels must be lists of the same length", source=path,
                             key=f"{where}.airfoil_position", show_value=False)
        positions = list(zip(ag, labels, strict=True))
        pos_key = f"{where}.airfoil_position"
    for k, (s, name) in enumerate(positions):
        if isinstance(s, bool) or not isinstance(s, (int, float)) or not 0.0 <= s <= 1.0:
            raise InputError("a spanwise position must be a number in [0, 1]", source=path,
                             key=f"{pos_key}[{k}]" if v2 else f"{pos_key}.grid[{k}]", value=s)
        if not isinstance(name, str):
            raise InputError("must be an airfoil name (text)", source=path,
                             key=f"{pos_key}[{k}].name" if v2 else f"{pos_key}.labels[{k}]",
                             value=name)
        if name not in polars:
            raise InputError(f"names an airfoil not in the file's airfoils ({', '.join(polars)})",
                             source=path, key=f"{where}.airfoils", value=name)
    pos = np.array([float(s) for s, _ in positions])
    if np.any(np.diff(pos) < 0):
        raise InputError("airfoil positions must not decrease", source=path,
                         key=f"{where}.airfoil_position", show_value=False)
    return pos, [n for _, n in positions]


def _origin(path: Path, where: str, chord_index: np.ndarray) -> Origin:
    """Each value of the assembled rotor under the windIO file's own key (stations are the
    chord grid's points between root and tip)."""
    src = str(path)
    station = {"r_m": "reference_axis.z", "chord_m": "chord", "twist_deg": "twist",
               "prebend_m": "reference_axis.x", "presweep_m": "reference_axis.y"}

    def at(col: str, i: int) -> tuple[str, str]:
        j = int(chord_index[i])
        if col == "chord_m":
            return src, f"{where}.chord.values[{j}]"
        return src, f"{where}.{station[col]} (at chord.grid[{j}])"

    return Origin({"blades": (src, "assembly.number_of_blades"),
                   "tip_radius_m": (src, f"{where}.reference_axis.z"),
                   "hub_radius_m": (src, "components.hub.diameter")}, at,
                  (src, f"{where}.chord.grid"))


def _airfoil_polars(d: dict[str, Any], path: Path, v2: bool) -> dict[str, Polar]:
    out: dict[str, Polar] = {}
    afs = d.get("airfoils")
    if not isinstance(afs, list) or not afs:
        raise InputError("missing the airfoils list", source=path, key="airfoils")
    for k, af in enumerate(afs):
        name = _get(af, "name", path)
        if not isinstance(name, str):
            raise InputError("must be a name (text)", source=path, key=f"airfoils[{k}].name",
                             value=name)
        key = f"airfoils[{k}] ({name})"
        if name in out:
            raise InputError("two airfoils have this name; positions could not tell them apart",
                             source=path, key=key, value=name)
        pols = af.get("polars") if isinstance(af, dict) else None
        if not isinstance(pols, list) or not pols:
            raise InputError("an airfoil needs polars", source=path, key=key)
        p = pols[0]
        if v2:
            sets = p.get("re_sets") if isinstance(p, dict) else None
            if not isinstance(sets, list) or not sets:
                raise InputError("a v2 polar needs re_sets", source=path, key=f"{key}.polars[0]")
            block, cl_key, cd_key = sets[0], "cl", "cd"
        else:
            block, cl_key, cd_key = p, "c_l", "c_d"
        ga, cl = _series(block, cl_key, path, f"{key}.{cl_key}")
        gd, cd = _series(block, cd_key, path, f"{key}.{cd_key}")
        for g, lab in ((ga, cl_key), (gd, cd_key)):
            if not v2 and np.any(np.abs(g) > math.pi + 0.01):
                j = int(np.flatnonzero(np.abs(g) > math.pi + 0.01)[0])
                raise InputError("the angle of attack must be in [-pi, pi] rad", source=path,
                                 key=f"{key}.{lab}.grid[{j}]", value=float(g[j]))
        ga, gd = (ga, gd) if v2 else (_rad_grid(ga), _rad_grid(gd))
        re = block.get("re") if isinstance(block, dict) else None
        if re is not None and (isinstance(re, bool) or not isinstance(re, (int, float))):
            raise InputError("must be a number > 0", source=path, key=f"{key}.re", value=re)
        for g, vals, lab, col in ((ga, cl, cl_key, "cl"), (gd, cd, cd_key, "cd")):
            zero = np.zeros(g.size)
            validate_polar(g, vals if col == "cl" else zero, vals if col == "cd" else zero,
                           lambda c, j, lab=lab, key=key: (str(path), f"{key}.{lab}."
                                                  f"{'grid' if c == 'alpha' else 'values'}[{j}]"),
                           reynolds=re, reynolds_where=(str(path), f"{key}.re"))
        alpha = np.union1d(ga, gd)
        out[name] = Polar(name, alpha, np.interp(alpha, ga, cl), np.interp(alpha, gd, cd),
                          None, float(re) if isinstance(re, (int, float)) else None,
                          f"{path} ({name})")
    return out


def _rad_grid(g: np.ndarray) -> np.ndarray:
    deg = np.degrees(g)
    if abs(g[0] + math.pi) < 0.01:
        deg[0] = -180.0
    if abs(g[-1] - math.pi) < 0.01:
        deg[-1] = 180.0
    return deg


def _blend(a: Polar, b: Polar, w: float, source: str) -> Polar:
    """(1 - w) a + w b at every angle of either table."""
    if a is b or w == 0.0:
        return a
    if w == 1.0:
        return b
    alpha = np.union1d(a.alpha_deg, b.alpha_deg)

    def mix(pa: np.ndarray, pb: np.ndarray) -> np.ndarray:
        return (1 - w) * np.interp(alpha, a.alpha_deg, pa) + w * np.interp(alpha, b.alpha_deg, pb)

    return Polar(f"{a.name}~{b.name}@{w:.3f}", alpha, mix(a.cl, b.cl), mix(a.cd, b.cd), None,
                 None, source)


def _by_thickness(stations: np.ndarray, pos: np.ndarray, names: list[str], d: dict[str, Any],
                  polars: dict[str, Polar], path: Path) -> list[Polar]:
    from scipy.interpolate import PchipInterpolator

    thick: dict[str, float] = {}
    for af in d["airfoils"]:
        key = f"airfoils ({af.get('name')}).relative_thickness"
        t = af.get("relative_thickness", af.get("rthick"))
        if isinstance(t, dict):  # v2: rthick may be a single value or {values: [...]}
            t = t.get("values", [None])[0]
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 < t <= 1.0:
            raise InputError("the thickness rule needs each airfoil's relative thickness in "
                             "(0, 1]", source=path, key=key, value=t)
        thick[af["name"]] = float(t)
    # PCHIP through the labelled positions (repeated positions: keep the last label)
    keep = np.concatenate([np.diff(pos) > 0, [True]])
    t_pos = np.array([thick[n] for n in names])[keep]
    t_span = PchipInterpolator(pos[keep], t_pos)(np.clip(stations, pos[0], pos[-1]))
    order = sorted(set(names), key=lambda n: thick[n])
    t_sorted = np.array([thick[n] for n in order])
    out = []
    for t in t_span:
        if t <= t_sorted[0]:
            out.append(polars[order[0]])
            continue
        if t >= t_sorted[-1]:
            out.append(polars[order[-1]])
            continue
        j = int(np.searchsorted(t_sorted, t, side="right")) - 1
        w = (t - t_sorted[j]) / (t_sorted[j + 1] - t_sorted[j])
        a, b = polars[order[j]], polars[order[j + 1]]
        out.append(_blend(a, b, float(w), f"{a.source} and {b.source}, blended by relative "
                                          f"thickness {t:.4f}"))
    return out


def _assign(s: float, pos: np.ndarray, names: list[str], polars: dict[str, Polar],
            rule: str) -> Polar:
    """The polar of a station at span position s (0..1) under ``rule``."""
    if rule == "nearest" or s <= pos[0] or s >= pos[-1]:
        j = int(np.argmin(np.abs(pos - s)))
        return polars[names[j]]
    j = int(np.searchsorted(pos, s, side="right")) - 1
    a, b = polars[names[j]], polars[names[j + 1]]
    if a is b or pos[j + 1] == pos[j]:
        return a
    w = float((s - pos[j]) / (pos[j + 1] - pos[j]))
    return _blend(a, b, w, f"{a.source} and {b.source}, blended {1 - w:.3f}/{w:.3f} by span")
