"""Steady design: the cable length or tow speed that meets a target (MODEL.md 10).

The design variable is one entry of the parameter vector (the length of a cable section,
with its element count fixed and its element length scaled) or the tow speed; the target is
the body depth or the layback. Steady solves of the one built model, warm-started from the
previous solve, bracket the target between the design bounds, then Brent's method on the
steady map finds it. Bounds on tension are checked on the solution. A target outside what
the bounds can reach is reported with the reachable range.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .steady import SteadyResult, SteadySolver, solve_steady
from .system import System


class DesignError(ValueError):
    """A design target that cannot be met; the message says why and what is reachable."""


@dataclass
class DesignResult:
    variable: str  # "length" [m] or "speed" [m/s]
    value: float
    steady: SteadyResult
    evaluations: int


def _measure(res: SteadyResult, target: str) -> float:
    return res.depth if target == "depth" else res.layback


def design(
    system: System,
    target_value: float,
    target: str = "depth",
    solve_for: str = "length",
    speed: float | None = None,
    section: int = 0,
    bounds: tuple[float, float] | None = None,
    max_tension: float | None = None,
    tolerance: float = 1e-3,
) -> DesignResult:
    """Find the section length [m] (solve_for "length", at tow `speed` [m/s]) or the tow
    speed [m/s] (solve_for "speed") that puts the body at `target_value` (depth or layback
    [m]). bounds: of the design variable (default 1 m to 5x the section length, or 0.2 to
    20 m/s); max_tension [N] at the tow point. Raises DesignError when unreachable."""
    if target not in ("depth", "layback"):
        raise ValueError(f"target must be 'depth' or 'layback', not {target!r}")
    if solve_for not in ("length", "speed"):
        raise ValueError(f"solve_for must be 'length' or 'speed', not {solve_for!r}")
    if not math.isfinite(target_value) or target_value <= 0:
        raise DesignError(f"target {target} = {target_value}: must be a number > 0 [m]")
    sc = system.scenario
    solver = SteadySolver(system)
    heading = np.array(sc.initial_tow_velocity)
    norm = np.linalg.norm(heading)
    heading = heading / norm if norm > 0 else np.array([1.0, 0.0, 0.0])
    base_speed = speed if speed is not None else float(np.linalg.norm(sc.initial_tow_velocity))
    name = f"cable.sections.{section}.length"
    if solve_for == "length":
        if section >= len(sc.cable.sections):
            raise DesignError(f"section {section}: the cable has {len(sc.cable.sections)} sections")
        lo, hi = bounds or (1.0, 5.0 * sc.cable.sections[section].length)
    else:
        lo, hi = bounds or (0.2, 20.0)
    state = {"guess": None, "count": 0, "last": None}

    def solve(x):
        if solve_for == "length":
            p, velocity = (
                system.with_parameters(**{name.replace(".", "__"): x}),
                base_speed * heading,
            )
        else:
            p, velocity = system.parameters, x * heading
        res = solve_steady(system, velocity, p=p, solver=solver, guess=state["guess"])
        state["count"] += 1
        if not res.converged:
            raise DesignError(f"steady solve failed at {solve_for} = {x:.3f}: {res.message}")
        state["guess"], state["last"] = res.q, res
        return res

    unit = "m" if solve_for == "length" else "m/s"
    ends = [solve(lo), solve(hi)]
    values = [_measure(r, target) for r in ends]
    if not min(values) <= target_value <= max(values):
        reach = f"reachable {min(values):.2f} to {max(values):.2f} m"
        raise DesignError(
            f"target {target} {target_value:.2f} m is unreachable with "
            f"{solve_for} in [{lo:g}, {hi:g}] {unit}: {reach}"
        )
    x = brentq(
        lambda v: _measure(solve(v), target) - target_value,
        lo,
        hi,
        xtol=tolerance * 1e-3,
        rtol=1e-10,
    )
    res = solve(x)
    if abs(_measure(res, target) - target_value) > tolerance:
        raise DesignError(f"could not meet {target} {target_value} m within {tolerance} m")
    if max_tension is not None and res.tension_tow_point > max_tension:
        tension = f"tension {res.tension_tow_point:.0f} N exceeds max_tension = {max_tension:.0f} N"
        raise DesignError(
            f"{solve_for} = {x:.3f} {unit} meets the target but the tow-point {tension}"
        )
    return DesignResult(solve_for, float(x), res, state["count"])
