"""towopt: dynamics, design and optimal control of cable-towed-body systems (NPFEM, CasADi).

The names below are imported on first use (PEP 562), so that `import towopt` and the command
line stay fast: the model and its solvers pull in CasADi, the results xarray, design scipy.
The equations are in docs/model.md.
"""

from importlib import import_module
from typing import TYPE_CHECKING

_HOMES = {
    "build_system": "system",
    "System": "system",
    "Layout": "system",
    "structure_key": "system",
    "load_scenario": "scenario",
    "parse_scenario": "scenario",
    "Scenario": "scenario",
    "solve_steady": "steady",
    "solve_steady_turn": "steady",
    "SteadySolver": "steady",
    "SteadyResult": "steady",
    "simulate": "simulation",
    "resume": "simulation",
    "Simulator": "simulation",
    "SimulationResult": "results",
    "load_result": "results",
    "Newmark": "integrators",
    "GeneralizedAlpha": "integrators",
    "TowPath": "towpath",
    "build_tow_path": "towpath",
    "design": "sizing",
    "DesignResult": "sizing",
    "linearize": "linear",
    "LinearModel": "linear",
    "frequency_response": "linear",
    "sea_state_response": "linear",
    "FrequencyResponse": "linear",
    "scenario_tow_path": "towpath",
    "calibrate": "calibration",
    "Observation": "calibration",
    "CalibrationResult": "calibration",
    "optimize": "ocp",
    "resimulate": "ocp",
    "load_problem": "ocp",
    "ShipLimits": "ocp",
    "OCPResult": "ocp",
    "Problem": "ocp",
    "UTurn": "ocp",
    "Corridor": "ocp",
    "DepthChange": "ocp",
    "Winch": "ocp",
    "Replay": "ocp",
    "load_sweep": "sweep",
    "run_sweep": "sweep",
    "generate_program": "codegen",
    "build_program": "codegen",
    "KNOT": "frames",
    "Status": "errors",
    "TowoptError": "errors",
    "InputError": "errors",
    "OutputError": "errors",
    "ScenarioError": "errors",
    "CompilerError": "errors",
    "SolveError": "errors",
    "SteadyError": "errors",
    "StrictError": "errors",
    "SimulationError": "errors",
    "DesignError": "errors",
    "OptimizationError": "errors",
    "CalibrationError": "errors",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str):
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'towopt' has no attribute {name!r}")
    value = getattr(import_module(f".{home}", __name__), name)
    globals()[name] = value  # the next access is a plain lookup
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:  # the same names, for type checkers and editors
    from .calibration import CalibrationResult, Observation, calibrate
    from .codegen import build_program, generate_program
    from .errors import (
        CalibrationError,
        CompilerError,
        DesignError,
        InputError,
        OptimizationError,
        OutputError,
        ScenarioError,
        SimulationError,
        SolveError,
        Status,
        SteadyError,
        StrictError,
        TowoptError,
    )
    from .frames import KNOT
    from .integrators import GeneralizedAlpha, Newmark
    from .linear import (
        FrequencyResponse,
        LinearModel,
        frequency_response,
        linearize,
        sea_state_response,
    )
    from .ocp import (
        Corridor,
        DepthChange,
        OCPResult,
        Problem,
        Replay,
        ShipLimits,
        UTurn,
        Winch,
        load_problem,
        optimize,
        resimulate,
    )
    from .results import SimulationResult, load_result
    from .scenario import Scenario, load_scenario, parse_scenario
    from .simulation import Simulator, resume, simulate
    from .sizing import DesignResult, design
    from .steady import SteadyResult, SteadySolver, solve_steady, solve_steady_turn
    from .sweep import load_sweep, run_sweep
    from .system import Layout, System, build_system, structure_key
    from .towpath import TowPath, build_tow_path, scenario_tow_path
