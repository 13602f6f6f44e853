"""Symbolic derivations (sympy) that generate or check compiled kernels of rom; run as scripts, not imported by rom."""
