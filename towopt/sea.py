"""The water the cable moves in (docs/model.md §2.7): the current, uniform or varying with
depth, as a small symbolic law.

The current at depth z [m, + down] is

    c(z) = c_uniform + scale R(rotation) [cx(z), cy(z), 0]

with c_uniform, scale and rotation entries of the environment parameters and (cx, cy) the
profile table interpolated by monotone piecewise cubic Hermite polynomials (Fritsch-Carlson
slopes): C1, no overshoot between rows, and zero slope at the first and last rows, so that
the constant extension above the first and below the last row joins it C1.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .frames import Symbolic

ENVIRONMENT_PARAMETERS = (
    "water_density",  # rho [kg/m^3]
    "gravity",  # g [m/s^2]
    "current_x",  # uniform current [m/s, global]
    "current_y",
    "current_z",
    "current_scale",  # multiplies the profile [-]
    "current_rotation_deg",  # turns the profile about the vertical, + from X to Y [deg]
)


@dataclass(frozen=True)
class CurrentProfile:
    """A current table: depths [m, increasing] and the components towards global X and Y
    [m/s] at them."""

    depth: tuple[float, ...]
    x: tuple[float, ...]
    y: tuple[float, ...]

    def slopes(self, values: tuple[float, ...]) -> np.ndarray:
        """Fritsch-Carlson slopes [1/s] of one component at the rows; 0 at the ends."""
        d, v = np.asarray(self.depth, float), np.asarray(values, float)
        secant = np.diff(v) / np.diff(d)
        m = np.zeros_like(v)
        for k in range(1, len(v) - 1):
            a, b = secant[k - 1], secant[k]
            if a * b > 0:  # weighted harmonic mean (Fritsch & Butland): monotone
                before, after = d[k] - d[k - 1], d[k + 1] - d[k]
                w1, w2 = 2 * after + before, after + 2 * before
                m[k] = (w1 + w2) / (w1 / a + w2 / b)
        return m

    def components(self, z: Symbolic) -> tuple[Symbolic, Symbolic]:
        """(cx, cy) [m/s] of the table at depth z [m], symbolic or numeric."""
        d = self.depth
        out = []
        for values in (self.x, self.y):
            m = self.slopes(values)
            value: Symbolic = values[-1]  # below the last row: constant
            for k in reversed(range(len(d) - 1)):
                h = d[k + 1] - d[k]
                t = (z - d[k]) / h
                cubic = (
                    (2 * t**3 - 3 * t**2 + 1) * values[k]
                    + (t**3 - 2 * t**2 + t) * h * m[k]
                    + (-2 * t**3 + 3 * t**2) * values[k + 1]
                    + (t**3 - t**2) * h * m[k + 1]
                )
                value = ca.if_else(z < d[k + 1], cubic, value)
            out.append(ca.if_else(z < d[0], values[0], value))  # above the first row
        return out[0], out[1]


def current_at(profile: CurrentProfile | None, z: Symbolic, env: Symbolic) -> Symbolic:
    """The current [m/s, global, 3] at depth z [m] for the environment parameters env
    (ENVIRONMENT_PARAMETERS); the uniform env[2:5] exactly when there is no profile."""
    uniform = env[2:5]
    if profile is None:
        return uniform
    cx, cy = profile.components(z)
    turn = env[6] * np.pi / 180
    c, s = ca.cos(turn), ca.sin(turn)
    return uniform + env[5] * ca.vertcat(c * cx - s * cy, s * cx + c * cy, 0)
