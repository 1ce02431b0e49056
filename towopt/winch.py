"""The winch on the top section during a run (docs/model.md §7.5): what it pays out when.

A length-controlled winch is a prescribed path of the top section's length and payout
rate: (t, p) -> p, setting the parameters `cable.sections.0.length` and `cable.payout_rate`
of each step from commanded lengths with trapezoidal speed profiles (rate and acceleration
limits), in closed form like the tow path, so compiled runs and generated C carry it. A
tension-controlled winch is part of the model instead (`system.build_system`: the cable's
length is a coordinate with the winch's drive equation), solved implicitly with the cable
in every step.
"""

import math

import casadi as ca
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
    stops before the next command (ScenarioError otherwise). `function`: t -> (length,
    rate) as closed-form CasADi expressions (so a run can compile it, and generated C
    carries it); calling the schedule evaluates it."""

    def __init__(self, commands, length0: float, max_rate: float, max_acceleration: float):
        t = ca.SX.sym("t")
        length, rate = ca.SX(length0), ca.SX(0.0)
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
            gone, speed = _trapezoid(t - t0, abs(distance), duration, cruise, max_acceleration)
            sign = math.copysign(1.0, distance)
            length = ca.if_else(t >= t0, level + sign * gone, length)
            rate = ca.if_else(t >= t0, sign * speed, rate)
            level = target
        self.function = ca.Function("winch_length", [t], [length, rate], ["t"], ["length", "rate"])

    def __call__(self, t: float) -> tuple[float, float]:
        length, rate = self.function(t)
        return float(length), float(rate)


def _trapezoid(tau, distance: float, duration: float, cruise: float, accel: float):
    """(distance gone [m], speed [m/s]) at time tau [s] into a trapezoidal move (held at its
    end after `duration`)."""
    ramp = (duration - cruise) / 2  # the acceleration and the deceleration phase
    top = accel * ramp  # the peak speed
    tau = ca.fmin(ca.fmax(tau, 0), duration)
    left = duration - tau
    gone = ca.if_else(
        tau <= ramp,
        accel * tau**2 / 2,
        ca.if_else(
            tau <= ramp + cruise,
            top * ramp / 2 + top * (tau - ramp),
            distance - accel * left**2 / 2,
        ),
    )
    speed = ca.if_else(
        tau <= ramp, accel * tau, ca.if_else(tau <= ramp + cruise, top, accel * left)
    )
    return gone, speed


def parameter_path(system, p: np.ndarray | None = None) -> ca.Function | None:
    """(t, p) -> p of a scenario's length-controlled [winch]: the parameters with the top
    section's length and the payout rate of the schedule at t (None without such a winch;
    a tension winch's length is a coordinate of the model, docs/model.md §7.5)."""
    spec = system.scenario.winch
    if spec is None or spec.mode != "length":
        return None
    law = LengthSchedule(
        spec.commands, system.scenario.cable.length, spec.max_rate, spec.max_acceleration
    )
    t, P = ca.SX.sym("t"), ca.SX.sym("p", system.parameters.size)
    i_length = system.parameter_index("cable.sections.0.length")
    i_rate = system.parameter_index("cable.payout_rate")
    below = sum(
        P[system.parameter_index(f"cable.sections.{s}.length")]
        for s in range(1, len(system.scenario.cable.sections))
    )
    length, rate = law.function(t)
    rows = [P[i] for i in range(P.numel())]
    rows[i_length], rows[i_rate] = length - below, rate
    return ca.Function("parameter_path", [t, P], [ca.vertcat(*rows)], ["t", "p"], ["p_t"])
