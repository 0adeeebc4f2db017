"""Numerics below the physics: root finders, quadrature weights, forward-mode (dual and jet)
numbers. They know nothing of rotors (docs/architecture.md)."""
