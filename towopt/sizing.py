"""Steady design: the cable length or tow speed that meets a target (docs/model.md §10.1).

The design variable is one entry of the parameter vector (the length of a cable section,
with its element count fixed and its element length scaled) or the tow speed; the target is
the body depth, the layback, or the tension at the tow point (a winch in tension mode: the
length paid out for a target pull). Steady solves of the one built model, warm-started from the
previous solve, bracket the target between the design bounds, then Brent's method on the
steady map finds it. The tension limit and the safety factor against breaking load are
checked on the solution. A target outside what
the bounds can reach is reported with the reachable range.
"""

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .errors import DesignError, InputError, Solved, Status
from .steady import SteadyResult, SteadySolver, solve_steady
from .system import System
from .towpath import start_position, start_velocity


@dataclass
class DesignResult(Solved):
    """The design variable's value and the steady state it gives (the last one tried when
    the design failed: see `status`, `message`)."""

    error: ClassVar[type[DesignError]] = DesignError
    status: Status
    message: str
    variable: str  # "length" [m] or "speed" [m/s]
    value: float
    steady: SteadyResult | None
    evaluations: int


TARGETS = {"depth": "m", "layback": "m", "tension": "N"}
"""Design targets and their units: body depth, layback, the tow point's end-force tension."""
TOLERANCES = {"m": 1e-3, "N": 0.1}
"""Default tolerance on the target, by unit."""


def _measure(res: SteadyResult, target: str) -> float:
    if target == "tension":
        return res.tension_tow_point
    return res.depth if target == "depth" else res.layback


def design(
    system: System,
    target_value: float,
    target: str = "depth",
    *,
    solve_for: str = "length",
    speed: float | None = None,
    section: int = 0,
    bounds: tuple[float, float] | None = None,
    max_tension: float | None = None,
    safety_factor: float | None = None,
    tolerance: float | None = None,
    throw: bool = True,
) -> DesignResult:
    """Find the section length [m] (solve_for "length", at tow `speed` [m/s]) or the tow
        speed [m/s] (solve_for "speed") that meets `target_value`: the body's depth or
        layback [m], or the tension at the tow point [N] (TARGETS), within `tolerance`
        (default TOLERANCES by unit). bounds: of the design variable (default 1 m to 5x
        the section length, or 0.2 to 20 m/s); max_tension [N]: on the largest tension in
        the cable (end forces included: the tow point's in a normal tow); safety_factor
        [-]: the least MBL / max tension of
        the sections that give a breaking load. An unreachable target (status UNREACHABLE,
    the message gives the reachable range) or a violated limit (LIMIT_EXCEEDED) raises
    DesignError carrying the result, or with throw=False returns it."""
    from scipy.optimize import brentq  # here, not at the top: scipy is slow to import

    if target not in TARGETS:
        raise InputError(f"target must be one of {', '.join(TARGETS)}, not {target!r}")
    tunit = TARGETS[target]
    tolerance = TOLERANCES[tunit] if tolerance is None else tolerance
    if solve_for not in ("length", "speed"):
        raise InputError(f"solve_for must be 'length' or 'speed', not {solve_for!r}")
    if solve_for == "speed" and speed is not None:
        raise InputError("a tow speed was given while solving for the speed: give one or the other")
    if not math.isfinite(target_value) or target_value <= 0:
        raise InputError(f"target {target} = {target_value}: must be a number > 0 [{tunit}]")
    sc = system.scenario
    if safety_factor is not None:
        if not (math.isfinite(safety_factor) and safety_factor > 0):
            raise InputError(f"safety_factor = {safety_factor}: must be a number > 0")
        if all(s.breaking_load is None for s in sc.cable.sections):
            raise InputError(
                f"safety_factor = {safety_factor:g} needs a breaking_load [N] on at least one "
                "cable section of the scenario"
            )
    solver = SteadySolver(system)
    heading = start_velocity(sc)
    norm = np.linalg.norm(heading)
    heading = heading / norm if norm > 0 else np.array([1.0, 0.0, 0.0])
    base_speed = speed if speed is not None else float(norm)
    tow_point = start_position(sc)  # once: a recorded track is read and fitted only here
    name = f"cable.sections.{section}.length"
    if solve_for == "length":
        if section >= len(sc.cable.sections):
            raise InputError(f"section {section}: the cable has {len(sc.cable.sections)} sections")
        lo, hi = bounds or (1.0, 5.0 * sc.cable.sections[section].length)
    else:
        lo, hi = bounds or (0.2, 20.0)
    state = {"guess": None, "count": 0}

    class _Failed(Exception):
        def __init__(self, x, res):
            self.x, self.res = x, res

    def solve(x):
        if solve_for == "length":
            p, velocity = system.with_parameters({name: x}), base_speed * heading
        else:
            p, velocity = system.parameters, x * heading
        res = solve_steady(
            system,
            velocity,
            p=p,
            solver=solver,
            guess=state["guess"],
            tow_point=tow_point,
            throw=False,
        )
        state["count"] += 1
        if not res.ok:
            raise _Failed(x, res)
        state["guess"] = res.q
        return res

    def outcome(status, message, x, res):
        out = DesignResult(status, message, solve_for, float(x), res, state["count"])
        return out.returned(throw)

    unit = "m" if solve_for == "length" else "m/s"
    try:
        ends = [solve(lo), solve(hi)]
        values = [_measure(r, target) for r in ends]
        if not min(values) <= target_value <= max(values):
            reach = f"reachable {min(values):.2f} to {max(values):.2f} {tunit}"
            message = (
                f"target {target} {target_value:.2f} {tunit} is unreachable with "
                f"{solve_for} in [{lo:g}, {hi:g}] {unit}: {reach}"
            )
            best = int(np.argmin([abs(v - target_value) for v in values]))
            return outcome(Status.UNREACHABLE, message, (lo, hi)[best], ends[best])
        miss = lambda v: _measure(solve(v), target) - target_value  # noqa: E731
        x = brentq(miss, lo, hi, xtol=tolerance * 1e-3, rtol=1e-10)
        res = solve(x)
    except _Failed as fail:
        message = f"steady solve failed at {solve_for} = {fail.x:.3f}: {fail.res.message}"
        return outcome(fail.res.status, message, fail.x, fail.res)
    if abs(_measure(res, target) - target_value) > tolerance:
        message = f"could not meet {target} {target_value} {tunit} within {tolerance} {tunit}"
        return outcome(Status.NOT_SOLVED, message, x, res)
    meets = f"{solve_for} = {x:.3f} {unit} meets the target, but"
    peak = max(res.loads, key=lambda load: load.max_tension)
    if max_tension is not None and peak.max_tension > max_tension:
        message = (
            f"{meets} section {peak.name!r} carries {peak.max_tension:.0f} N, above "
            f"max_tension = {max_tension:.0f} N"
        )
        return outcome(Status.LIMIT_EXCEEDED, message, x, res)
    rated = [load for load in res.loads if load.safety_factor is not None]
    weakest = min(rated, key=lambda load: load.safety_factor or 0.0, default=None)
    if safety_factor is not None and weakest and (weakest.safety_factor or 0.0) < safety_factor:
        message = (
            f"{meets} section {weakest.name!r} has a safety factor of "
            f"{weakest.safety_factor:.2f} (MBL {weakest.breaking_load:.0f} N / "
            f"{weakest.max_tension:.0f} N), below the {safety_factor:g} required"
        )
        return outcome(Status.LIMIT_EXCEEDED, message, x, res)
    return outcome(Status.SUCCESS, "", x, res)
