"""towopt: dynamics, design and optimal control of cable-towed-body systems (NPFEM, CasADi)."""

from .frames import KNOT
from .scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from .steady import SteadyError, SteadyResult, SteadySolver, solve_steady
from .system import System, build_system

__all__ = [
    "KNOT",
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
