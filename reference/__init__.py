"""Exudyn reference model of the wing (ANCF thin plate on a torsion-sprung root)."""
