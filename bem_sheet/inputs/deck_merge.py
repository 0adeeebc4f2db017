"""A case file that names an OpenFAST deck or a windIO file: the deck's rotor, blade,
operating point and model read first, then the case file's own keys over them."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..model.values import choice
from .casefile import only_keys
from .openfast import DECK_WIND_SPEED_M_S, Deck, read_deck, warn_notes
from .windio import POLAR_RULES, read_windio


def merge_deck(rotor_t: dict[str, Any], blade_t: dict[str, Any], op_t: dict[str, Any],
                model_t: dict[str, Any], src: str, base_dir: Path, read: Deck | None = None):
    """A case that names an OpenFAST deck or a windIO file: its values, then the case's
    own keys."""
    if "windio" in blade_t:
        if "elastodyn" in rotor_t or "aerodyn" in blade_t:
            raise InputError("name either an OpenFAST deck or a windIO file, not both",
                             source=src, key="blade.windio", show_value=False)
        only_keys(rotor_t, ("precone_deg", "tilt_deg", "hub_height_m"), src, "rotor")
        only_keys(blade_t, ("windio", "polar_rule", "straight", "reynolds"), src, "blade")
        spec = blade_t["windio"]
        if not isinstance(spec, str) or not spec:
            raise InputError("must be a file name (text)", source=src, key="blade.windio",
                             value=spec)
        wpath = Path(spec) if Path(spec).is_absolute() else base_dir / spec
        if not wpath.is_file():
            raise InputError("no such file", source=src, key="blade.windio", value=str(wpath))
        rule = choice(blade_t.get("polar_rule", "thickness"), src, "blade.polar_rule",
                      POLAR_RULES)
        deck = read if read is not None else read_windio(wpath, polar_rule=rule)[0]
        return merged_tables(deck, rotor_t, blade_t, op_t, model_t, drop=())
    for t, key, table_name in ((rotor_t, "elastodyn", "rotor"), (blade_t, "aerodyn", "blade")):
        if key not in t:
            raise InputError("an OpenFAST deck needs both [rotor] elastodyn and [blade] aerodyn",
                             source=src, key=f"{table_name}.{key}")
        if not isinstance(t[key], str) or not t[key]:
            raise InputError("must be a file name (text)", source=src, key=f"{table_name}.{key}",
                             value=t[key])
    only_keys(rotor_t, ("elastodyn", "precone_deg", "tilt_deg", "hub_height_m"), src, "rotor")
    only_keys(blade_t, ("aerodyn", "straight", "reynolds", "accept_deck_notes"), src, "blade")
    ad = Path(blade_t["aerodyn"])
    ed = Path(rotor_t["elastodyn"])
    # absolute: the deck's own paths (polars, blade file) are relative to the deck's folder
    ad, ed = ((p if p.is_absolute() else base_dir / p).absolute() for p in (ad, ed))
    for p, key in ((ad, "blade.aerodyn"), (ed, "rotor.elastodyn")):
        if not p.is_file():
            raise InputError("no such file", source=src, key=key, value=str(p))
    deck = read_deck(ad, ed)
    warn_notes(unaccepted_notes(deck.notes, blade_t.get("accept_deck_notes", []), src))
    return merged_tables(deck, rotor_t, blade_t, op_t, model_t, drop=("elastodyn",))


#: A word of a deck note that looks like an AeroDyn key (AFAeroMod, SkewMod, TwrPotent).
AERODYN_KEY = r"\b(?=\w*[a-z])(?=\w*[A-Z]\w*[A-Z])\w+"


def unaccepted_notes(notes: list[str], accepted: Any, src: str) -> list[str]:
    """The deck's notes (what it asks for that bem_sheet does not model) less those the case
    file accepts by name: ``[blade] accept_deck_notes = ["AFAeroMod", "SkewMod", "TwrPotent"]``
    silences each note that names one of these AeroDyn keys. A listed key that no note names
    is refused, so the list stays a true record of what the case leaves out."""
    key = "blade.accept_deck_notes"
    if not isinstance(accepted, list) or len(accepted) > 20 or not all(
            isinstance(k, str) and k.isidentifier() for k in accepted):
        raise InputError("must be a list of at most 20 AeroDyn key names", source=src, key=key,
                         value=accepted)
    named = [set(re.findall(r"[A-Za-z_]\w*", note)) for note in notes]
    keys = sorted({w for note in notes for w in re.findall(AERODYN_KEY, note)})
    for k in accepted:
        if not any(k in words for words in named):
            raise InputError(f"names no note of this deck (its notes name: {', '.join(keys)})",
                             source=src, key=key, value=k)
    return [note for note, words in zip(notes, named, strict=True)
            if not any(k in words for k in accepted)]


def merged_tables(deck: Deck, rotor_t: dict[str, Any], blade_t: dict[str, Any], op_t: dict[str, Any],
            model_t: dict[str, Any], drop: tuple[str, ...]):
    """The deck's rotor, blade, operating and model tables with the case's keys over them
    (``drop``: the case's keys that named the deck)."""
    straight = blade_t.get("straight", False) is True
    geometry = {"prebend_tip_m": 0.0 if straight else deck.blade["prebend_tip_m"],
                "presweep_tip_m": 0.0 if straight else deck.blade["presweep_tip_m"]}
    rotor = {**deck.rotor, **geometry,
             **{k: v for k, v in rotor_t.items() if k not in drop}}
    op = dict(deck.operating)
    if "omega_rad_s" in op_t or "rotor_speed_rpm" in op_t:
        op.pop("rotor_speed_rpm", None)
        op.pop("omega_rad_s", None)
    op.update(op_t)
    op.setdefault("wind_speed_m_s", DECK_WIND_SPEED_M_S)
    return deck, rotor, blade_t, op, {**deck.model, **model_t}


__all__ = ["AERODYN_KEY", "merge_deck", "merged_tables", "unaccepted_notes"]
