"""The summary a DMST result prints (:class:`DmstSummary`): its repr in a terminal and its
``_repr_html_`` in a notebook, as :class:`bem_sheet.hawt.rotor.BemResult`'s."""

from __future__ import annotations

import html
from typing import Any


class DmstSummary:
    """The headline numbers of a :class:`~bem_sheet.vawt.dmst.DmstResult` (its ``rotor``,
    ``curve`` and ``passes``): the tip speed ratios, the largest Cp (D11, net of the struts)
    with its x and Ct (D12), and the points converged."""

    def summary(self) -> dict[str, Any]:
        """Title, the tip speed ratios' count and range (-), the largest Cp with its x and Ct,
        the points converged, and the passes."""
        c = self.curve  # type: ignore[attr-defined]
        nan = float("nan")
        best = c.loc[c["cp"].idxmax()] if len(c) and c["cp"].notna().any() else None
        return {"title": self.rotor.title,  # type: ignore[attr-defined]
                "points": len(c), "x_min": float(c["x"].min()) if len(c) else nan,
                "x_max": float(c["x"].max()) if len(c) else nan,
                "cp_max": nan if best is None else float(best["cp"]),
                "x_at_cp_max": nan if best is None else float(best["x"]),
                "ct_at_cp_max": nan if best is None else float(best["ct"]),
                "converged": int(c["converged"].sum()) if len(c) else 0,
                "passes": self.passes}  # type: ignore[attr-defined]

    def __repr__(self) -> str:
        s = self.summary()
        return (f"DmstResult({s['title'] or '(untitled rotor)'!r}: {s['points']} tip speed "
                f"ratios {s['x_min']:.4g} to {s['x_max']:.4g}, Cp max {s['cp_max']:.4f} at x "
                f"{s['x_at_cp_max']:.4g} (Ct {s['ct_at_cp_max']:.4f}), converged "
                f"{s['converged']}/{s['points']})")

    def _repr_html_(self) -> str:
        s = self.summary()
        rows = [("tip speed ratios", f"{s['points']}: {s['x_min']:.4g} to {s['x_max']:.4g}"),
                ("Cp max", f"{s['cp_max']:.4f} at x {s['x_at_cp_max']:.4g}"),
                ("Ct there", f"{s['ct_at_cp_max']:.4f}"),
                ("converged", f"{s['converged']}/{s['points']}"), ("passes", str(s["passes"]))]
        body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
        return (f"<table><caption>DmstResult: {html.escape(s['title'] or '(untitled rotor)')}"
                f"</caption>{body}</table>")
