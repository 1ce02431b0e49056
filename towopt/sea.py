"""The water the cable moves in (docs/model.md §2.7, §2.8): the current, uniform or varying
with depth, and the seabed, as small symbolic laws.

The current at depth z [m, + down] is

    c(z) = c_uniform + scale R(rotation) [cx(z), cy(z), 0]

with c_uniform, scale and rotation entries of the environment parameters and (cx, cy) the
profile table. The seabed lies at depth d(x) (flat: a parameter; a bathymetry profile along
global X: a table) and pushes up on what penetrates it, by a smoothed penalty. Tables are
interpolated by monotone piecewise cubic Hermite polynomials (Fritsch-Carlson slopes): C1,
no overshoot between rows, and zero slope at the first and last rows, so that the constant
extension beyond them joins C1.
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
    "seabed_depth",  # a flat seabed's depth, or the offset added to a bathymetry table [m]
    "seabed_stiffness",  # penalty per unit length of cable on the bed [N/m^2]
    "seabed_damping_ratio",  # of critical, 2 sqrt(k m), per unit length and for the body [-]
    "seabed_body_stiffness",  # the body's contact penalty [N/m]
    "seabed_body_clearance",  # [m] from the body's CG (or node) down to where it touches
)
SEABED_BLEND = 1e-3
"""[m] Half-width of the C1 blend of the seabed's penalty around first contact: exact
k (penetration) beyond it, zero above it."""


def monotone_slopes(knots: tuple[float, ...], values: tuple[float, ...]) -> np.ndarray:
    """Fritsch-Carlson slopes of a table at its rows (weighted harmonic mean of the secants
    where they agree in sign, else 0); 0 at the first and last rows."""
    d, v = np.asarray(knots, float), np.asarray(values, float)
    secant = np.diff(v) / np.diff(d)
    m = np.zeros_like(v)
    for k in range(1, len(v) - 1):
        a, b = secant[k - 1], secant[k]
        if a * b > 0:  # Fritsch & Butland: monotone between rows
            before, after = d[k] - d[k - 1], d[k + 1] - d[k]
            w1, w2 = 2 * after + before, after + 2 * before
            m[k] = (w1 + w2) / (w1 / a + w2 / b)
    return m


def monotone_table(knots: tuple[float, ...], values: tuple[float, ...], s: Symbolic) -> Symbolic:
    """The table at s (symbolic or numeric): cubic Hermite between rows, constant beyond."""
    m = monotone_slopes(knots, values)
    value: Symbolic = values[-1]  # beyond the last row: constant
    for k in reversed(range(len(knots) - 1)):
        h = knots[k + 1] - knots[k]
        t = (s - knots[k]) / h
        cubic = (
            (2 * t**3 - 3 * t**2 + 1) * values[k]
            + (t**3 - 2 * t**2 + t) * h * m[k]
            + (-2 * t**3 + 3 * t**2) * values[k + 1]
            + (t**3 - t**2) * h * m[k + 1]
        )
        value = ca.if_else(s < knots[k + 1], cubic, value)
    return ca.if_else(s < knots[0], values[0], value)  # before the first row


@dataclass(frozen=True)
class CurrentProfile:
    """A current table: depths [m, increasing] and the components towards global X and Y
    [m/s] at them."""

    depth: tuple[float, ...]
    x: tuple[float, ...]
    y: tuple[float, ...]

    def components(self, z: Symbolic) -> tuple[Symbolic, Symbolic]:
        """(cx, cy) [m/s] of the table at depth z [m], symbolic or numeric."""
        return monotone_table(self.depth, self.x, z), monotone_table(self.depth, self.y, z)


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


@dataclass(frozen=True)
class Seabed:
    """The seabed: flat at the depth parameter, or a bathymetry table along global X
    (x [m], depth [m]) to which the parameter adds (0 by default)."""

    x: tuple[float, ...] = ()
    depth: tuple[float, ...] = ()

    def depth_at(self, x: Symbolic, env: Symbolic) -> Symbolic:
        """Seabed depth [m] under global X = x."""
        if not self.x:
            return env[7]
        return env[7] + monotone_table(self.x, self.depth, x)


def penetration_force(
    seabed: Seabed | None,
    x: Symbolic,
    v: Symbolic,
    env: Symbolic,
    stiffness: Symbolic,
    damping: Symbolic,
    clearance: Symbolic = 0.0,
) -> Symbolic:
    """The seabed's push [N, or N/m, global, 3] on a point at x [m] (its lowest point
    `clearance` [m] below) moving at v [m/s]: up (-Z), `stiffness` times the penetration p
    beyond SEABED_BLEND, blended C1 to 0 above the bed, and `damping` times the downward
    speed while in contact (weighted by the blend's slope, 0..1). Normal to a flat bed,
    vertical on a sloping one (small slopes). No friction."""
    if seabed is None:
        return ca.DM.zeros(3)
    p = x[2] + clearance - seabed.depth_at(x[0], env)
    b = SEABED_BLEND
    ramp = ca.if_else(p >= b, p, ca.if_else(p <= -b, 0, (p + b) ** 2 / (4 * b)))
    touch = ca.if_else(p >= b, 1, ca.if_else(p <= -b, 0, (p + b) / (2 * b)))
    return -ca.vertcat(0, 0, stiffness * ramp + damping * v[2] * touch)
