"""Validation of the reduced model: the paper's checks and the cross-check against the reference."""
