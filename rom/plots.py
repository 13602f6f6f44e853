"""Figures of the reduced model's results (matplotlib, Agg backend, saved to files)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .io import save_figure  # noqa: E402


def plot_histories(res, path, title: str | None = None):
    """Pitch, twist, lift, drag and power over time (degrees and mN at the edge)."""
    t = res.t / res.case.kinematics.period
    fig, ax = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    ax[0].plot(t, np.degrees(res.pitch), label="root pitch $\\eta$")
    ax[0].plot(t, np.degrees(res.tip_pitch), label="tip pitch $\\eta+\\eta^{ela}(R)$")
    ax[0].plot(t, np.degrees(res.q[:, 0]), "k:", label="sweep $\\phi$")
    ax[0].set_ylabel("angle [deg]")
    ax[1].plot(t, np.degrees(res.tip_twist), label="tip twist $\\eta^{ela}(R)$")
    ax[1].set_ylabel("twist [deg]")
    ax[2].plot(t, res.lift * 1e3, label="lift")
    ax[2].plot(t, res.drag * 1e3, label="drag")
    ax[2].set_ylabel("force [mN]")
    for y, lab in ((res.power_total, "total"), (res.power_aero, "aerodynamic"),
                   (res.power_inertial, "inertial"), (res.power_elastic, "elastic")):
        ax[3].plot(t, y * 1e3, label=lab)
    ax[3].set_ylabel("power [mW]")
    ax[3].set_xlabel("t / T")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    if title:
        ax[0].set_title(title)
    save_figure(fig, path)
    return path
