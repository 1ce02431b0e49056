"""towopt: dynamics, design and optimal control of cable-towed-body systems (NPFEM, CasADi)."""

from .calibration import Observation, calibrate
from .codegen import generate_program
from .design import DesignError, design
from .frames import KNOT
from .integrators import GeneralizedAlpha, Newmark
from .linearize import LinearModel, linearize
from .ocp import Problem, ShipLimits, optimize, resimulate
from .results import SimulationResult, load_result
from .scenario import Scenario, ScenarioError, load_scenario, parse_scenario
from .simulate import SimulationError, Simulator, resume, simulate
from .steady import SteadyError, SteadyResult, SteadySolver, solve_steady, solve_steady_turn
from .sweep import load_sweep, run_sweep
from .system import System, build_system
from .towpath import TowPath, build_tow_path

__all__ = [
    "DesignError",
    "LinearModel",
    "Observation",
    "Problem",
    "ShipLimits",
    "calibrate",
    "design",
    "generate_program",
    "linearize",
    "load_sweep",
    "optimize",
    "resimulate",
    "resume",
    "run_sweep",
    "solve_steady_turn",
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
