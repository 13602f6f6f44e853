"""Standard cases, defined once and shared by the tests, the reference and the comparison.

The paper's Sec. 3 wing is the default of :class:`rom.params.Case`; this module names the variants the
paper studies: the Fig. 4 wings (twist-order convergence) and the Fig. 5/6 static load cases.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .checks import nonnegative
from .params import Case, Kinematics, ModelParams, ParameterError, WingParams

#: Young's moduli of the paper's Fig. 4 wings [Pa]
FIG4_YOUNG_MODULI = (1e8, 1e7, 1e6, 1e5)
#: f = 25 Hz, k_eta = 5e-4 N m/rad for the Fig. 4 wings (paper Sec. 3)
FIG4_FREQUENCY = 25.0
FIG4_ROOT_STIFFNESS = 5e-4


def paper_case(**wing_overrides) -> Case:
    """The paper's Sec. 3 wing (50 x 20 x 1 mm, 50 mg), phi_m = 60 deg, f = 25 Hz, quadratic twist."""
    return Case(wing=dataclasses.replace(WingParams(), **wing_overrides))


def fig4_case(young_modulus: float, order: int = 2) -> Case:
    """One of the paper's Fig. 4 wings (f = 25 Hz, k_eta = 5e-4 N m/rad) with a twist polynomial of ``order``."""
    return Case(
        wing=WingParams(young_modulus=young_modulus, root_stiffness=FIG4_ROOT_STIFFNESS),
        kinematics=Kinematics(frequency=FIG4_FREQUENCY),
        model=ModelParams(order=order),
    )


@dataclass(frozen=True)
class StaticLoadCase:
    """A static load case of the paper's plate validation (Sec. 3, Fig. 5).

    Both loads act in the fixed out-of-plane direction +y_c of the undeformed plate.
    'Aerodynamic' line load on the chord line z_c0 = -chord_fraction * c: A0 (x/R)^2 [N/m].
    'Inertial' area load, uniform along the chord: B0 x/R [N/m^2].
    """

    name: str
    A0: float  # [N/m], line-load intensity at the tip
    B0: float  # [N/m^2], area-load intensity at the tip
    chord_fraction: float = 0.4  # [-], line-load position behind the leading edge, as a fraction of c

    def __post_init__(self):
        nonnegative("StaticLoadCase", "A0", self.A0)
        nonnegative("StaticLoadCase", "B0", self.B0)
        f = nonnegative("StaticLoadCase", "chord_fraction", self.chord_fraction)
        if f > 1.0:
            raise ParameterError(f"StaticLoadCase.chord_fraction must be in [0, 1], got {f!r}")

    def scaled(self, factor: float) -> "StaticLoadCase":
        """The same case with both loads multiplied by ``factor`` (load stepping, small-load limits)."""
        return dataclasses.replace(self, A0=self.A0 * factor, B0=self.B0 * factor)


#: The paper's three load cases (Fig. 6): same resultant force, 1e-3 N, for all three.
STATIC_CASES = {
    "a": StaticLoadCase("a", A0=6e-2, B0=0.0),
    "b": StaticLoadCase("b", A0=0.0, B0=2.0),
    "c": StaticLoadCase("c", A0=3e-2, B0=1.0),
}


def static_case(name: str) -> StaticLoadCase:
    """Look up a static load case by its letter, with a clear error for an unknown one."""
    try:
        return STATIC_CASES[name]
    except KeyError:
        raise ParameterError(f"static load case must be one of {sorted(STATIC_CASES)}, got {name!r}") from None
