"""The winch on the top section during a run (docs/model.md §7.5): what it pays out when.

A length-controlled winch is a schedule of the top section's length and payout rate for
the time stepper: the parameters `cable.sections.0.length` and `cable.payout_rate` of each
step, following commanded lengths with trapezoidal speed profiles (rate and acceleration
limits). A tension-controlled winch is part of the model instead (`system.build_system`:
the cable's length is a coordinate with the winch's drive equation), solved implicitly with
the cable in every step.
"""

import math

import numpy as np

from .errors import ScenarioError


def _move(distance: float, rate: float, accel: float) -> tuple[float, float]:
    """(duration [s], time at full rate [s]) of a trapezoidal move over `distance` [m]."""
    if distance * accel <= rate**2:  # never reaches the full rate: a triangle
        return 2 * math.sqrt(distance / accel), 0.0
    return distance / rate + rate / accel, distance / rate - rate / accel


class LengthSchedule:
    """The whole cable's length [m] and payout rate [m/s] in time from the winch's commands
    (time [s], length [m]): each move starts at its command's time from the length the
    previous one reached, accelerates at `max_acceleration`, runs at up to `max_rate`, and
    stops before the next command (ScenarioError otherwise)."""

    def __init__(self, commands, length0: float, max_rate: float, max_acceleration: float):
        self.moves = []  # (start time, start length, signed distance, duration, cruise time)
        level = length0
        for k, (t0, target) in enumerate(commands):
            distance = target - level
            duration, cruise = _move(abs(distance), max_rate, max_acceleration)
            if k + 1 < len(commands) and t0 + duration > commands[k + 1][0] + 1e-9:
                raise ScenarioError(
                    f"winch.commands.{k}: moving from {level:g} to {target:g} m takes "
                    f"{duration:.1f} s at max_rate {max_rate:g} m/s and max_acceleration "
                    f"{max_acceleration:g} m/s^2, past the next command at "
                    f"{commands[k + 1][0]:g} s"
                )
            self.moves.append((t0, level, distance, duration, cruise))
            level = target
        self.accel, self.length0 = max_acceleration, length0

    def __call__(self, t: float) -> tuple[float, float]:
        length, rate = self.length0, 0.0
        for t0, start, distance, duration, cruise in self.moves:
            if t < t0:
                break
            sign, tau = math.copysign(1.0, distance), min(t - t0, duration)
            ramp = (duration - cruise) / 2  # the acceleration and deceleration phases
            top = self.accel * ramp  # the peak rate
            if tau <= ramp:
                gone, rate = self.accel * tau**2 / 2, self.accel * tau
            elif tau <= ramp + cruise:
                gone, rate = top * ramp / 2 + top * (tau - ramp), top
            else:
                left = duration - tau
                gone, rate = abs(distance) - self.accel * left**2 / 2, self.accel * left
            length, rate = start + sign * gone, sign * rate
        return length, rate


class WinchSchedule:
    """t -> p for the simulator: the system's parameters with the top section's length and
    payout rate from the winch (`accept` passes on accepted states to a controller)."""

    def __init__(self, system, winch, p: np.ndarray):
        self.system, self.winch, self.p = system, winch, np.asarray(p, float)
        self.i_length = system.parameter_index("cable.sections.0.length")
        self.i_rate = system.parameter_index("cable.payout_rate")
        self.below = float(np.sum(self._section_lengths(self.p))) - self.p[self.i_length]

    def _section_lengths(self, p):
        n = len(self.system.scenario.cable.sections)
        return [p[self.system.parameter_index(f"cable.sections.{s}.length")] for s in range(n)]

    def __call__(self, t: float) -> np.ndarray:
        length, rate = self.winch(t)
        p = self.p.copy()
        p[self.i_length], p[self.i_rate] = length - self.below, rate
        return p


def winch_schedule(system, p: np.ndarray | None = None) -> WinchSchedule | None:
    """The parameter schedule of a scenario's length-controlled [winch] (None without one,
    or for a tension winch: its length is a coordinate of the model, docs/model.md §7.5)."""
    spec = system.scenario.winch
    if spec is None or spec.mode != "length":
        return None
    p = system.parameters if p is None else np.asarray(p, float)
    law = LengthSchedule(
        spec.commands, system.scenario.cable.length, spec.max_rate, spec.max_acceleration
    )
    return WinchSchedule(system, law, p)
