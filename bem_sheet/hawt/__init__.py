"""Horizontal-axis rotors: airfoil lookup, corrections, element kernel, solvers, case files, API."""
