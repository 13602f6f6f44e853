"""Draws docs/figures/frames.png: the frames of the model (docs/theory.md).

    python docs/figures/frames.py [PNG]

(a) the wing in 3D with the inertial frame i, the sweep-heave frame A (sweep phi about z_i; heave theta = 0 here),
the co-rotating frame c (pitch eta about the leading edge) and the elastic frame e of one chord (twist eta_ela);
(b) that chord seen from the tip, in frame A: its total pitch psi = eta + eta_ela, the axes y_e, z_e, a centre of
pressure d c behind the leading edge, and the angle of attack alpha between the chord velocity and +z_e.
Illustration only: the angles are chosen for legibility, not computed by the model.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


R, C = 1.0, 0.4  # span and chord (drawing units)
PHI, ETA, TIP_TWIST = math.radians(35.0), math.radians(30.0), math.radians(35.0)
X_E = 0.75 * R  # the chord whose elastic frame is drawn


def twist(x):
    """eta_ela(x): quadratic, zero at the root (Eq. 4 with n = 2, here a pure x^2 shape)."""
    return TIP_TWIST * (x / R) ** 2


def arrow3(ax, o, v, color, label, lw=1.6):
    ax.quiver(*o, *v, color=color, lw=lw, arrow_length_ratio=0.12)
    p = np.asarray(o) + 1.12 * np.asarray(v)
    ax.text(*p, label, color=color, fontsize=10, ha="center", va="center")


def panel_3d(ax):
    RA = rot_z(PHI)
    Rc = RA @ rot_x(ETA)
    o = np.zeros(3)
    for k, name in enumerate("xyz"):
        arrow3(ax, o, 0.5 * np.eye(3)[k], "0.45", f"${name}_i$", lw=1.0)
    for k, name in enumerate("xyz"):
        arrow3(ax, o, (1.25 if k == 0 else 0.4) * Rc[:, k], "C0", f"${name}_c$")
    # the twisted mid-surface: chord at x is a straight line from the LE, turned by psi = eta + eta_ela(x)
    xs = np.linspace(0.0, R, 25)
    zs = np.linspace(-C, 0.0, 6)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    P = np.empty(X.shape + (3,))
    for i, x in enumerate(xs):
        Re = Rc @ rot_x(twist(x))
        for j, z in enumerate(zs):
            P[i, j] = Re @ np.array([x, 0.0, z])
    ax.plot_surface(P[..., 0], P[..., 1], P[..., 2], color="C1", alpha=0.35, linewidth=0)
    le = np.array([RA @ rot_x(ETA) @ [x, 0, 0] for x in xs])
    te = P[:, 0]
    ax.plot(*le.T, color="k", lw=2.0)
    ax.plot(*te.T, color="C1", lw=1.0)
    ax.text(*(le[len(le) // 2] + [0.0, 0.0, 0.07]), "LE (pitch axis)", fontsize=8)
    ax.text(*(te[len(te) // 3] - [0.0, 0.0, 0.08]), "TE", fontsize=8)
    # undeformed root chord and the elastic frame at X_E
    Re = Rc @ rot_x(twist(X_E))
    oe = Re @ [X_E, 0, 0]
    ax.plot(*np.array([oe, Re @ [X_E, 0, -C]]).T, color="C3", lw=2.0)
    ax.text(*(Re @ [X_E, 0, -C] - [0, 0, 0.06]), "chord at $x_e$", color="C3", fontsize=8)
    for k, name in enumerate("xyz"):
        if k:
            arrow3(ax, oe, 0.3 * Re[:, k], "C3", f"${name}_e$")
    # sweep angle in the x_i-y_i plane
    a = np.linspace(0.0, PHI, 20)
    ax.plot(0.45 * np.cos(a), 0.45 * np.sin(a), 0 * a, color="0.3", lw=1.0)
    ax.text(0.5 * math.cos(PHI / 2), 0.5 * math.sin(PHI / 2), 0.0, r"$\phi$", fontsize=11)
    ax.set_xlim(-0.1, 1.0)
    ax.set_ylim(-0.2, 0.9)
    ax.set_zlim(-0.5, 0.6)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=24, azim=-12)
    ax.set_axis_off()
    ax.set_title("(a) frames: inertial i, co-rotating c = A R_x(eta), elastic e of a chord", fontsize=9)


def panel_tip(ax):
    psi = ETA + twist(X_E)
    ey = np.array([math.cos(psi), math.sin(psi)])  # (y, z) components in frame A
    ez = np.array([-math.sin(psi), math.cos(psi)])
    yc = np.array([math.cos(ETA), math.sin(ETA)])
    zc = np.array([-math.sin(ETA), math.cos(ETA)])
    ax.annotate("", xy=(0.0, 1.15), xytext=(0.0, -1.15), arrowprops=dict(arrowstyle="->", color="0.5"))
    ax.annotate("", xy=(1.15, 0.0), xytext=(-1.15, 0.0), arrowprops=dict(arrowstyle="->", color="0.5"))
    ax.text(1.17, -0.07, "$y_A$", color="0.4")
    ax.text(0.04, 1.15, "$z_A$", color="0.4")
    ax.plot([0, 0], [0, -1], color="0.6", ls="--", lw=1.0)
    ax.text(0.03, -1.02, "chord at rest", color="0.5", fontsize=8)
    ax.plot([0, -ez[0]], [0, -ez[1]], color="C1", lw=3.0)  # the chord: LE at 0, TE at -c e_z
    ax.plot(0, 0, "ko")
    ax.text(-0.2, 0.05, "LE", fontsize=9)
    ax.text(-ez[0] + 0.04, -ez[1] - 0.08, "TE", fontsize=9)
    for v, name, col in ((yc, "y_c", "C0"), (zc, "z_c", "C0"), (ey, "y_e", "C3"), (ez, "z_e", "C3")):
        ax.annotate("", xy=0.8 * v, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color=col, lw=1.6))
        ax.text(*(0.88 * v), f"${name}$", color=col, fontsize=11, ha="center", va="center")
    # angles from z_A: eta to z_c, psi to z_e
    for r, a0, a1, lab in ((0.3, 0.0, ETA, r"$\eta$"), (0.45, ETA, psi, r"$\eta^{ela}$")):
        a = np.linspace(a0, a1, 20)
        ax.plot(-r * np.sin(a), r * np.cos(a), color="k", lw=0.8)
        am = 0.5 * (a0 + a1)
        ax.text(-(r + 0.08) * math.sin(am), (r + 0.08) * math.cos(am), lab, fontsize=10, ha="center")
    # a centre of pressure at d c behind the LE, with its force along y_e
    d = 0.6
    cp = -d * ez
    ax.plot(*cp, "o", mfc="w", mec="k")
    ax.annotate("", xy=cp + 0.35 * ey, xytext=cp, arrowprops=dict(arrowstyle="->", color="C2", lw=1.6))
    ax.text(*(cp + 0.42 * ey), r"$F_k\, e_{y_e}$ at $d_k c$", color="C2", fontsize=9, ha="left")
    # chord velocity and the angle of attack, measured from +z_e
    v = np.array([-0.95, 0.25])
    v = 0.7 * v / np.linalg.norm(v)
    ax.annotate("", xy=v, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="C4", lw=1.6))
    ax.text(*(1.1 * v), r"$v_e$ (LE point)", color="C4", fontsize=9, ha="right")
    a_v, a_z = math.atan2(v[1], v[0]), math.atan2(ez[1], ez[0])
    a = np.linspace(a_z, a_v, 20)
    ax.plot(0.22 * np.cos(a), 0.22 * np.sin(a), color="C4", lw=0.8)
    ax.text(0.3 * math.cos(0.5 * (a_z + a_v)) - 0.05, 0.3 * math.sin(0.5 * (a_z + a_v)), r"$\alpha$", color="C4")
    ax.set_xlim(-1.25, 1.25)
    ax.set_ylim(-1.25, 1.25)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("(b) a chord seen from the tip (frame A): psi = eta + eta_ela", fontsize=9)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out = Path(argv[0]) if argv else Path(__file__).with_suffix(".png")
    fig = plt.figure(figsize=(11, 5))
    panel_3d(fig.add_subplot(1, 2, 1, projection="3d"))
    panel_tip(fig.add_subplot(1, 2, 2))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
