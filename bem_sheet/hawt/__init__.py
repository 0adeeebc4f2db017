"""Horizontal-axis rotor physics: the element equations (:mod:`.element`), the kernel, the
solvers, the derivative passes, operation, design and optimisation. It takes validated cases
and reads no files (docs/architecture.md)."""
