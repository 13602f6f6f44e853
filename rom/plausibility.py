"""Warnings for runs that are possible but implausible: the input is valid, the result probably is not.

Hard errors (impossible input) are refused in ``__post_init__`` of the parameter dataclasses; these checks
only warn (the CLI prints them on stderr and lists them under ``warnings`` in its JSON). They cost a few
arithmetic operations and one pass over the analysed cycle.

Beyond the paper: the mode estimates below are textbook single-mode estimates used only to size the time
step, not part of the model: the root-pitch mode of the rigid plate on its spring, f = sqrt(k_eta / I_LE) / 2 pi
with I_LE = m c^2 / 3 (the plate about its leading edge, air's added inertia left out, so an upper bound), and
the first Saint-Venant torsion mode of a clamped-free plate strip, f = (1 / 4 R) sqrt(GJ / I_p) with
GJ = E c h^3 / (6 (1 + nu)) (docs/theory.md) and I_p = rho_w h c^3 / 3.
"""
from __future__ import annotations

import math

import numpy as np

#: Newton tolerances above this are loose (the default is 1e-10)
LOOSE_NEWTON_TOL = 1e-6
#: fewer Newmark steps than this per period of a resolved mode is too coarse
MIN_STEPS_PER_MODE = 10
#: modes above this multiple of the flapping frequency respond quasi-statically: left unresolved on purpose
RESOLVED_HARMONICS = 10.0
#: fewer steps than this per flapping cycle resolves the prescribed motion only coarsely
MIN_STEPS_PER_CYCLE = 50
#: a root or tip pitch amplitude beyond this [rad] means the wing flips over
MAX_PITCH = math.pi
#: the analysed cycle is taken as periodic if its end state matches its start within this share of amplitude
PERIODICITY_TOL = 0.05


def mode_frequencies(case) -> dict[str, float]:
    """Estimated natural frequencies [Hz] of the modes the time step must resolve (module docstring)."""
    w = case.wing
    out = {}
    if case.model.prescribed_pitch is None:
        inertia = w.mass * w.chord**2 / 3.0
        out["root-pitch mode"] = math.sqrt(w.root_stiffness / inertia) / (2.0 * math.pi)
    if not case.model.rigid:
        gj = w.young_modulus * w.chord * w.thickness**3 / (6.0 * (1.0 + w.poisson_ratio))
        ip = w.density * w.thickness * w.chord**3 / 3.0
        out["first torsion mode"] = math.sqrt(gj / ip) / (4.0 * w.span)
    return out


def settings_warnings(case) -> list[str]:
    """Warnings about a case before it runs (loose tolerance, transient, coarse steps)."""
    s, f = case.solver, case.kinematics.frequency
    out = []
    if s.newton_tol > LOOSE_NEWTON_TOL:
        out.append(f"newton_tol = {s.newton_tol:g} is loose (default 1e-10): the power and the amplitudes carry "
                   f"errors of that order; use <= {LOOSE_NEWTON_TOL:g}")
    if s.cycles < 2:
        out.append("cycles = 1: the analysed cycle is the start-up transient, not the periodic state; use >= 2 "
                   "(default 3)")
    if s.steps_per_cycle < MIN_STEPS_PER_CYCLE:
        out.append(f"steps_per_cycle = {s.steps_per_cycle} resolves the flapping cycle coarsely; use >= "
                   f"{MIN_STEPS_PER_CYCLE} (default 500)")
    h = 1.0 / (f * s.steps_per_cycle)
    for name, fm in mode_frequencies(case).items():
        if fm <= RESOLVED_HARMONICS * f and 1.0 / (fm * h) < MIN_STEPS_PER_MODE:
            need = math.ceil(MIN_STEPS_PER_MODE * fm / f)
            out.append(f"steps_per_cycle = {s.steps_per_cycle} gives {1.0 / (fm * h):.1f} steps per period of the "
                       f"{name} (about {fm:.3g} Hz); use >= {need}")
    return out


def result_warnings(case, metrics, pitch=None) -> list[str]:
    """Warnings about a finished run's metrics (and, if given, its root-pitch history over the analysed cycle)."""
    out = []
    if not metrics.lift_mean_N > 0:
        out.append(f"mean lift is {metrics.lift_mean_N:.4g} N (not positive): power per kg of lift is "
                   "meaningless (printed as inf)")
    for label, amp in (("root pitch", metrics.pitch_amplitude), ("tip pitch", metrics.tip_pitch_amplitude)):
        if math.isfinite(amp) and amp > MAX_PITCH:
            out.append(f"{label} amplitude {math.degrees(amp):.0f} deg is beyond 180 deg: the wing flips over "
                       "(check the stiffnesses, the thickness and the frequency)")
    if pitch is not None and len(pitch) > 2 and case.solver.cycles >= 2:
        pitch = np.asarray(pitch, dtype=float)
        amp = max(float(np.max(np.abs(pitch))), 1e-12)
        drift = abs(float(pitch[-1] - pitch[0]))
        if drift > PERIODICITY_TOL * amp:
            out.append(f"the analysed cycle is not periodic yet: root pitch differs by {math.degrees(drift):.2g} "
                       f"deg ({100 * drift / amp:.0f} % of its amplitude) between its start and end; simulate "
                       "more cycles")
    return out
