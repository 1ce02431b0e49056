"""towopt: dynamics, design and optimal control of cable-towed-body systems (NPFEM, CasADi)."""

from .frames import KNOT
from .integrators import GeneralizedAlpha, Newmark
from .results import SimulationResult, load_result
from .scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from .simulate import SimulationError, Simulator, simulate
from .steady import SteadyError, SteadyResult, SteadySolver, solve_steady
from .system import System, build_system
from .towpath import TowPath, build_tow_path

__all__ = [
    "KNOT",
    "GeneralizedAlpha",
    "Newmark",
    "SimulationError",
    "SimulationResult",
    "Simulator",
    "TowPath",
    "build_tow_path",
    "load_result",
    "simulate",
    "Scenario",
    "ScenarioError",
    "SteadyError",
    "SteadyResult",
    "SteadySolver",
    "System",
    "build_system",
    "load_scenario",
    "parse_scenario",
    "solve_steady",
]
