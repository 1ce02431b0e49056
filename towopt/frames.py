"""Frames, rotations and units (docs/model.md §1).

Global frame OXYZ: X forward, Y starboard, Z down (sea surface Z = 0). Body frame Gxyz:
x forward, y starboard, z down. Euler angles h = (roll, pitch, yaw), sequence yaw-pitch-roll.
All functions here accept CasADi symbols (SX or MX) or numbers.
"""

from typing import Any, TypeAlias

import casadi as ca
import numpy as np

Symbolic: TypeAlias = Any
"""A CasADi expression (SX, MX or DM) or a number: CasADi's overloaded stubs cannot follow
the SX / MX / number mixtures these laws are written for, so it is left open."""

KNOT = 0.514444
"""One knot [m/s]."""


def global_to_body(h: Symbolic) -> Symbolic:
    """Rotation matrix T(h) taking a global vector to body axes: v_b = T v_g."""
    cx, sx = ca.cos(h[0]), ca.sin(h[0])
    cy, sy = ca.cos(h[1]), ca.sin(h[1])
    cz, sz = ca.cos(h[2]), ca.sin(h[2])
    return ca.vertcat(
        ca.horzcat(cy * cz, cy * sz, -sy),
        ca.horzcat(-cx * sz + sx * sy * cz, cx * cz + sx * sy * sz, sx * cy),
        ca.horzcat(sx * sz + cx * sy * cz, -sx * cz + cx * sy * sz, cx * cy),
    )


def euler_rate_matrix(h: Symbolic) -> Symbolic:
    """A(h) with body angular velocity omega = A(h) h_dot [rad/s, body axes] (Eq. 25)."""
    cx, sx = ca.cos(h[0]), ca.sin(h[0])
    cy, sy = ca.cos(h[1]), ca.sin(h[1])
    return ca.vertcat(
        ca.horzcat(1, 0, -sy),
        ca.horzcat(0, cx, sx * cy),
        ca.horzcat(0, -sx, cx * cy),
    )


def smooth_norm(v: Symbolic, delta: float) -> Symbolic:
    """|v| regularized as sqrt(v.v + delta^2), smooth at v = 0 [units of v]."""
    return ca.sqrt(ca.dot(v, v) + delta**2)


def lead_angles(force: Any, course: Any) -> tuple[Any, Any]:
    """(declination, azimuth) [deg] of the line of a force [..., 3, global, Z down]: its
    angle below the horizontal, and its horizontal direction as a relative bearing from
    the horizontal `course` [..., 3] (0 ahead, 90 to starboard, 180 astern, in [0, 360));
    a zero course is read as X. NumPy arrays (docs/model.md §8.3)."""
    f, c = np.asarray(force, float), np.asarray(course, float)
    declination = np.degrees(np.arctan2(f[..., 2], np.hypot(f[..., 0], f[..., 1])))
    heading = np.arctan2(c[..., 1], c[..., 0])  # atan2(0, 0) = 0: along X
    azimuth = np.degrees(np.arctan2(f[..., 1], f[..., 0]) - heading) % 360.0
    return declination, azimuth
