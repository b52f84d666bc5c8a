"""Symbolic derivations (SymPy); the only package of the project that imports sympy."""
