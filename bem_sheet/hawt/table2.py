"""Swift's Table 2 as a DataFrame that keeps a renamed column's old name readable.

Table 2's in-plane force coefficient (Swift eq. 5.7) was the column ``ct``, the name Table 3
gives the rotor's thrust coefficient (eq. 5.16); it is ``c_inplane`` now. For one minor
version :class:`Table2Frame` and its rows still read ``ct`` as ``c_inplane``, with a
``DeprecationWarning``.
"""

from __future__ import annotations

import warnings
from typing import Any

import pandas as pd

#: Table 2's in-plane force coefficient C_T = C_L sin(phi) - C_D cos(phi) (Swift eq. 5.7),
#: distinct from the rotor's thrust coefficient ``ct`` of Table 3 (eq. 5.16).
IN_PLANE_COLUMN = "c_inplane"
#: Its old name, kept working (with a DeprecationWarning) for one minor version.
DEPRECATED_IN_PLANE_COLUMN = "ct"


def _warn_in_plane_name() -> None:
    warnings.warn(f"Table 2's column {DEPRECATED_IN_PLANE_COLUMN!r} (the in-plane coefficient, "
                  f"eq. 5.7) is now {IN_PLANE_COLUMN!r}; {DEPRECATED_IN_PLANE_COLUMN!r} is "
                  "Table 3's thrust coefficient (eq. 5.16). The old name goes in the next minor "
                  "version", DeprecationWarning, stacklevel=3)  # the caller of t2["ct"]


class Table2Row(pd.Series):
    """A row of :class:`Table2Frame` (``iterrows``, ``iloc[i]``): ``row.ct`` and ``row["ct"]``
    still read ``c_inplane``, with a DeprecationWarning (one minor version)."""

    @property
    def _constructor(self) -> type[pd.Series]:
        return pd.Series

    def _aliased(self) -> bool:
        index = self.index
        return DEPRECATED_IN_PLANE_COLUMN not in index and IN_PLANE_COLUMN in index

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str) and key == DEPRECATED_IN_PLANE_COLUMN and self._aliased():
            _warn_in_plane_name()
            return super().__getitem__(IN_PLANE_COLUMN)
        return super().__getitem__(key)

    def __getattr__(self, name: str) -> Any:
        if name == DEPRECATED_IN_PLANE_COLUMN and self._aliased():
            _warn_in_plane_name()
            return super().__getitem__(IN_PLANE_COLUMN)
        return super().__getattr__(name)


class Table2Frame(pd.DataFrame):
    """Swift's Table 2 (one row per blade section): a DataFrame whose deprecated column name
    ``ct`` still reads the in-plane coefficient ``c_inplane`` (eq. 5.7), with a
    DeprecationWarning, for one minor version (``t2["ct"]``, ``t2.ct``, ``t2[[..., "ct"]]``
    and the rows' ``row.ct``)."""

    @property
    def _constructor(self) -> type[Table2Frame]:
        return Table2Frame

    @property
    def _constructor_sliced(self) -> type[pd.Series]:
        return Table2Row

    def _aliased(self) -> bool:
        cols = self.columns
        return DEPRECATED_IN_PLANE_COLUMN not in cols and IN_PLANE_COLUMN in cols

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, str) and key == DEPRECATED_IN_PLANE_COLUMN and self._aliased():
            _warn_in_plane_name()
            return super().__getitem__(IN_PLANE_COLUMN).rename(DEPRECATED_IN_PLANE_COLUMN)
        if isinstance(key, list) and DEPRECATED_IN_PLANE_COLUMN in key and self._aliased():
            _warn_in_plane_name()
            new = [IN_PLANE_COLUMN if k == DEPRECATED_IN_PLANE_COLUMN else k for k in key]
            return super().__getitem__(new).rename(
                columns={IN_PLANE_COLUMN: DEPRECATED_IN_PLANE_COLUMN})
        return super().__getitem__(key)

    def __getattr__(self, name: str) -> Any:
        if name == DEPRECATED_IN_PLANE_COLUMN and self._aliased():
            _warn_in_plane_name()
            return super().__getitem__(IN_PLANE_COLUMN).rename(DEPRECATED_IN_PLANE_COLUMN)
        return super().__getattr__(name)
