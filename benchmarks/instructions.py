"""Benchmark by instruction count: what a job costs, free of the machine's timing noise.

Runs a job (``sweep``: the 1000-point NREL 5MW sweep of bench_solver.py; ``power``: the
NREL 5MW power curve of bench_operation.py; ``surface``: its 50 x 50 Cp surface) under
valgrind's callgrind, counting the instructions executed inside the timed calls only
(collection is switched on inside ``itertools.starmap``, which runs them), and prints
instructions per call. With ``--baseline DIR`` (a checkout or an unpacked copy of another
commit: a folder holding ``bem_sheet/``) it counts the same job there in the same run
and prints the ratio. Instructions are not time (cache misses and mispredicted branches
cost time without instructions), but between two versions of the same numpy code they
track it, and on a shared machine whose timings wander by 20-100 % they repeat to 0.1 %.

    python3 benchmarks/instructions.py power [--calls 10] [--baseline /tmp/old]

Needs valgrind (``apt-get install valgrind``).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

JOB = """
import itertools, sys, warnings
sys.path.insert(0, {src!r})
import numpy as np
import bem_sheet
warnings.simplefilter("ignore")
case = bem_sheet.load_case("nrel5mw_flat")
jobs = {{
    "sweep": lambda: bem_sheet.sweep(case, tsr=np.linspace(3.0, 14.0, 1000)),
    "power": lambda: bem_sheet.power_curve(case),
    "surface": lambda: bem_sheet.cp_surface(case, tsr=np.linspace(2.0, 14.0, 50),
                                            pitch_deg=np.linspace(-2.0, 30.0, 50)),
}}
job = jobs[{job!r}]
job(); job()  # warm: imports, caches, work arrays
list(itertools.starmap(job, [()] * {calls}))
"""


def count(src: Path, job: str, calls: int) -> float:
    """Instructions per call of ``job`` with the bem_sheet found in ``src``."""
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as fh:
        fh.write(JOB.format(src=str(src), job=job, calls=calls))
    proc = subprocess.run(
        ["valgrind", "--tool=callgrind", "--collect-atstart=no", "--toggle-collect=starmap_next",
         "--callgrind-out-file=/dev/null", sys.executable, fh.name],
        capture_output=True, text=True, check=True)
    Path(fh.name).unlink()
    found = re.search(r"Collected\s*:\s*(\d+)", proc.stderr)
    if not found:
        raise SystemExit(f"no instruction count in valgrind's output:\n{proc.stderr[-2000:]}")
    return int(found.group(1)) / calls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("job", choices=("sweep", "power", "surface"))
    ap.add_argument("--calls", type=int, default=10)
    ap.add_argument("--baseline", type=Path, help="a folder holding another bem_sheet/")
    args = ap.parse_args()
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    here = count(ROOT, args.job, args.calls)
    print(f"{args.job}, this tree: {here / 1e6:.2f} M instructions per call")
    if args.baseline is not None:
        base = count(args.baseline.resolve(), args.job, args.calls)
        print(f"{args.job}, baseline {args.baseline}: {base / 1e6:.2f} M instructions per call;"
              f" this tree / baseline = {here / base:.3f}")


if __name__ == "__main__":
    main()
