"""Work arrays the solver's inner loop reuses from one evaluation to the next.

The residual (kernel), the airfoil lookup (airfoil) and the root finder (solvers) write
their temporaries into arrays kept per thread instead of new ones: see :class:`Scratch`.
"""

from __future__ import annotations

import threading

import numpy as np


class Scratch:
    """Work arrays that the root finder's inner loop reuses from one evaluation to the next.

    Every residual evaluation needs some twenty temporaries the size of the active set;
    allocated afresh, each large one costs the operating system's page faults again once
    freed memory is returned to it (benchmarks/README.md). Each
    thread keeps one (:func:`thread_scratch`). ``scratch(name, m)`` is the first ``m``
    entries of the array kept under ``name``, grown when a larger one is asked for;
    ``scratch.at(m)`` maps names to those views (``at(m)["sin"]``), the form the kernel
    uses: a dictionary lookup costs less than a call, which matters on small problems.
    Gathers into them use ``take(..., out=..., mode="wrap")``: with the default
    mode="raise" numpy buffers ``out``, which costs time; the
    indices are in range, where "wrap" changes nothing.
    """

    def __init__(self) -> None:
        self._arrays: dict[str, np.ndarray] = {}
        self._views: dict[int, WorkViews] = {}

    #: Longest array kept (elements); longer ones are new on every request, so a thread
    #: holds at most some 45 arrays of this length (about 24 MB) after a large solve.
    MAX_KEPT = 65_536

    def __call__(self, name: str, m: int, dtype: type = float, rows: int = 1) -> np.ndarray:
        if m > self.MAX_KEPT:
            return np.empty(m if rows == 1 else (rows, m), dtype)
        a = self._arrays.get(name)
        if a is None or a.size < rows * m:
            if a is not None:  # grown: drop the views that keep the old array alive
                self._views.clear()
            a = self._arrays[name] = np.empty(rows * m, dtype)
        a = a[:rows * m]
        return a if rows == 1 else a.reshape(rows, m)

    def at(self, m: int) -> WorkViews:
        """The work arrays of length ``m`` by name (see :data:`WORK_ARRAYS`)."""
        if m > self.MAX_KEPT:  # new arrays, kept by the returned views only
            return WorkViews(None, m)
        v = self._views.get(m)
        if v is None:
            if len(self._views) > 64:
                self._views.clear()
            v = self._views[m] = WorkViews(self, m)
        return v


#: Work arrays that are not one row of floats: name -> (dtype, rows).
WORK_ARRAYS: dict[str, tuple[type, int]] = {
    "loss": (float, 2), "af_bucket": (np.intp, 1), "af_row": (np.intp, 1),
    "af_up": (bool, 1), "ch_same": (bool, 1), "ch_b": (bool, 1), "ch_stop": (bool, 1),
    "ch_best1": (bool, 1), "ch_mask": (np.int64, 1)}


class WorkViews(dict):
    """Name -> work array of one length (:meth:`Scratch.at`), made on first use; with no
    Scratch, new arrays (the same code then allocates as usual)."""

    def __init__(self, scratch: Scratch | None, m: int) -> None:
        super().__init__()
        self._scratch, self._m = scratch, m

    def __missing__(self, name: str) -> np.ndarray:
        dtype, rows = WORK_ARRAYS.get(name, (float, 1))
        if self._scratch is None:
            return np.empty(self._m if rows == 1 else (rows, self._m), dtype)
        a = self[name] = self._scratch(name, self._m, dtype, rows)
        return a


_local = threading.local()


def thread_scratch() -> Scratch:
    """This thread's :class:`Scratch`, kept from one solve to the next (a solve runs its
    evaluations one after another, so one set of work arrays per thread serves them all)."""
    s = getattr(_local, "scratch", None)
    if s is None:
        s = _local.scratch = Scratch()
    return s
