"""twistwing reduced-order model of a twistable flapping wing (Wang, Goosen, van Keulen)."""
from .params import (G0, Case, CustomLaw, FluidParams, Harmonic, Kinematics, ModelParams, ParameterError,
                     SolverSettings, WingParams)
from .simulation import SimulationResult, simulate
from .threaded import simulate_many

__all__ = ["G0", "Case", "CustomLaw", "FluidParams", "Harmonic", "Kinematics", "ModelParams", "ParameterError",
           "SolverSettings", "WingParams", "SimulationResult", "simulate",
           "simulate_many"]
