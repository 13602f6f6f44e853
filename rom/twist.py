"""Twist model: polynomial twist angle along the span and the elastic displacement field (Eq. 3-5)."""
from __future__ import annotations

import numpy as np

from .checks import integer


def twist_coefficients(order: int) -> np.ndarray:
    """Matrix C with eta_ela(x) = sum_i (x/R)^i sum_j C[i-1, j] q_j (Eq. 4-5, in the normalised span x/R).

    q_j is the twist angle at x = (j+1) R / n, so C is the inverse of the Vandermonde matrix of Eq. 5.
    """
    n = integer("twist", "order", order, 1, 5)
    xi = np.arange(1, n + 1) / n
    V = xi[:, None] ** np.arange(1, n + 1)[None, :]  # V[k, i] = (k R/n)^i / R^i
    return np.linalg.inv(V)


def shape_functions(x, order: int, span: float):
    """Twist shape functions N_j(x), N_j'(x), N_j''(x) (Eq. 4-5); arrays of shape (len(x), order).

    eta_ela(x) = N(x) @ q; N_j(0) = 0 (no twist at the root) and N_j(kR/n) = delta_jk.
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    C = twist_coefficients(order)
    n = C.shape[0]
    xi = x / span
    p = np.arange(1, n + 1)
    P0 = xi[:, None] ** p
    P1 = p * xi[:, None] ** (p - 1) / span
    P2 = p * (p - 1) * np.where(p >= 2, xi[:, None] ** np.maximum(p - 2, 0), 0.0) / span**2
    return P0 @ C, P1 @ C, P2 @ C


def displacement_c(x0, z0, q_twist, u_tip, order: int, span: float):
    """Elastic displacement [u_x, u_y, u_z] of mid-surface points (x0, z0) in the co-rotating frame (Eq. 3)."""
    x0, z0 = np.broadcast_arrays(np.asarray(x0, float), np.asarray(z0, float))
    N, _, _ = shape_functions(x0.ravel(), order, span)
    e = (N @ np.asarray(q_twist, float)).reshape(x0.shape)
    return np.stack([u_tip * x0 / span, -z0 * np.sin(e), z0 * (np.cos(e) - 1.0)], axis=-1)
