"""Towed bodies (docs/model.md §3): the 6-DOF rigid body and the 3-DOF point mass, symbolically.

Rigid body generalized coordinates qb = [Xb (3, global CG position, m), h (3, Euler angles
roll, pitch, yaw, rad)]. Its residual is written in these coordinates: the translation rows
are Eq. 23 (global, N) and the rotation rows the symmetrized Eq. 29 (N m), so that adding
J^T f of a force f applied at a body point gives the coupled equations exactly.
"""

import math
from collections.abc import Mapping

import casadi as ca

from .cable import FLOW_REGULARIZATION
from .frames import Symbolic, euler_rate_matrix, global_to_body, smooth_norm
from .sea import ENVIRONMENT_PARAMETERS, CurrentProfile, Seabed, current_at, penetration_force

COEFFICIENTS = (
    *("CD0", "CDa2", "CDb2"),  # axial force CX = -(CD0 + CDa2 a^2 + CDb2 b^2)
    *("CYb", "CYr"),  # side force CY = CYb b + CYr r'
    *("CZ0", "CZa", "CZq"),  # normal force CZ = CZ0 + CZa a + CZq q'
    *("CKp",),  # roll moment CK = CKp p'
    *("CM0", "CMa", "CMq"),  # pitch moment CM = CM0 + CMa a + CMq q'
    *("CNb", "CNr"),  # yaw moment CN = CNb b + CNr r'
)
RIGID_PARAMETERS = (
    ("mass", "volume", "Ixx", "Iyy", "Izz")
    + ("buoyancy_x", "buoyancy_y", "buoyancy_z", "tow_point_x", "tow_point_y", "tow_point_z")
    + ("reference_area", "reference_length")
    + COEFFICIENTS
)
POINT_PARAMETERS = ("mass", "volume", "drag_area", "added_mass", "lift_area")
"""A point mass's numbers (docs/model.md §3.6, §4.1): mass [kg], displaced volume [m^3],
drag area Cd A [m^2], added mass [kg], and lift area CL A [m^2] of a depressor's downforce
(negative: upward)."""
PITCH_LIMIT = math.radians(85.0)
"""The Euler-angle body is singular at |pitch| = 90 deg: runs stop, and the optimal control
bounds roll and pitch, before this."""


def _split(p: Symbolic, names: tuple[str, ...]) -> dict[str, Symbolic]:
    return {n: p[i] for i, n in enumerate(names)}


def angular_rate_derivative(h: Symbolic, h_dot: Symbolic) -> Symbolic:
    """B(h, h_dot) = d(A h_dot)/dh . h_dot, so that omega_dot = A h_ddot + B [rad/s^2]."""
    return ca.jtimes(euler_rate_matrix(h) @ h_dot, h, h_dot)


def hydrodynamic_loads(
    rel_velocity_body: Symbolic,
    omega: Symbolic,
    q_dyn_area: Symbolic,
    k: Mapping[str, Symbolic],
    length: Symbolic,
) -> tuple[Symbolic, Symbolic]:
    """Quasi-steady force [N] and moment about G [N m] in body axes (docs/model.md §3).

    rel_velocity_body: (u, v, w) [m/s], body velocity through the water; omega (p, q, r).
    k: dict of COEFFICIENTS. Rate terms are written as q S l C p l/(2V) = rho V S l^2 C p/4,
    which stays finite as V -> 0.
    """
    u, v, w = rel_velocity_body[0], rel_velocity_body[1], rel_velocity_body[2]
    speed = smooth_norm(rel_velocity_body, FLOW_REGULARIZATION)
    # atan2(w, u) by the half-angle formula: smooth everywhere but on the reverse-flow axis
    alpha = 2 * ca.atan(w / (ca.sqrt(u**2 + w**2 + FLOW_REGULARIZATION**2) + u))
    beta = ca.asin(v / speed)
    qs = q_dyn_area * speed**2  # q S [N]
    rate = q_dyn_area * speed * length / 2  # q S l / (2V) [N s]
    p, q, r = omega[0], omega[1], omega[2]
    force = ca.vertcat(
        -qs * (k["CD0"] + k["CDa2"] * alpha**2 + k["CDb2"] * beta**2),
        qs * k["CYb"] * beta + rate * k["CYr"] * r,
        qs * (k["CZ0"] + k["CZa"] * alpha) + rate * k["CZq"] * q,
    )
    moment = length * ca.vertcat(
        rate * k["CKp"] * p,
        qs * (k["CM0"] + k["CMa"] * alpha) + rate * k["CMq"] * q,
        qs * k["CNb"] * beta + rate * k["CNr"] * r,
    )
    return force, moment


def rigid_body_function(
    current: CurrentProfile | None = None, seabed: Seabed | None = None
) -> ca.Function:
    """Rigid body residual and tow point kinematics, in the current at the CG's depth. On a
    seabed the body rests on four points of its body frame, (+-l/2, +-l/8, clearance) with l
    its reference length: each carries a quarter of the contact stiffness and damping, so
    that a grounded body is held level by the bed as well as up (docs/model.md §2.8).

    Inputs: qb, vb, ab [6 each], pb [RIGID_PARAMETERS], env [ENVIRONMENT_PARAMETERS].
    Outputs: r [6] (body equations, generalized), tow_point [3, m], tow_point_velocity [3],
    tow_point_acceleration [3] (all global), J [3x6] = d tow_point / d qb.
    """
    qb, vb, ab = (ca.SX.sym(n, 6) for n in ("qb", "vb", "ab"))
    pb = ca.SX.sym("pb", len(RIGID_PARAMETERS))
    env = ca.SX.sym("env", len(ENVIRONMENT_PARAMETERS))
    k = _split(pb, RIGID_PARAMETERS)
    rho, g = env[0], env[1]
    water = current_at(current, qb[2], env)
    h, h_dot, h_ddot = qb[3:], vb[3:], ab[3:]
    T = global_to_body(h)
    A = euler_rate_matrix(h)
    omega = A @ h_dot
    omega_dot = A @ h_ddot + angular_rate_derivative(h, h_dot)
    inertia = ca.diag(ca.vertcat(k["Ixx"], k["Iyy"], k["Izz"]))
    r_b = ca.vertcat(k["buoyancy_x"], k["buoyancy_y"], k["buoyancy_z"])
    r_t = ca.vertcat(k["tow_point_x"], k["tow_point_y"], k["tow_point_z"])

    ez = ca.DM([0, 0, 1])
    buoyancy = -rho * k["volume"] * g * ez  # global
    rel_body = T @ (vb[:3] - water)
    f_h, m_h = hydrodynamic_loads(
        rel_body, omega, 0.5 * rho * k["reference_area"], k, k["reference_length"]
    )
    translation = k["mass"] * ab[:3] - k["mass"] * g * ez - buoyancy - T.T @ f_h
    torque = m_h + ca.cross(r_b, T @ buoyancy)
    rotation = A.T @ (inertia @ omega_dot + ca.cross(omega, inertia @ omega) - torque)
    residual = ca.vertcat(translation, rotation)
    if seabed is not None:  # the bed's pushes at the corners, as generalized forces J^T f
        half, stiffness = k["reference_length"] / 2, env[10] / 4
        damping = 2 * env[9] * ca.sqrt(env[10] * k["mass"]) / 4
        for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
            corner = qb[:3] + T.T @ ca.vertcat(sx * half, sy * half / 4, env[11])
            Jc = ca.jacobian(corner, qb)
            push = penetration_force(seabed, corner, Jc @ vb, env, stiffness, damping)
            residual = residual - Jc.T @ push

    tow_point = qb[:3] + T.T @ r_t
    J = ca.jacobian(tow_point, qb)
    velocity = J @ vb
    acceleration = ca.jtimes(velocity, ca.vertcat(qb, vb), ca.vertcat(vb, ab))
    return ca.Function(
        "rigid_body",
        [qb, vb, ab, pb, env],
        [residual, tow_point, velocity, acceleration, J],
        ["qb", "vb", "ab", "pb", "env"],
        ["r", "tow_point", "tow_point_velocity", "tow_point_acceleration", "J"],
    )


def point_body_function(
    current: CurrentProfile | None = None, seabed: Seabed | None = None
) -> ca.Function:
    """A point mass (the body at the cable's end, or an attachment in the line): residual
    [3, N] from (x, v, a, pb, env) (docs/model.md §3.6).

    (m + ma) a - (m - rho V) g ez + 1/2 rho CdA |u| u - 1/2 rho CLA |u_h|^2 ez - F_bed, with
    u = v - Vc the velocity through the water (Vc the current at its depth), u_h its
    horizontal part (the downforce of a depressor, lift area CLA), F_bed the seabed's push
    (stiffness env[10], clearance env[11]).
    """
    x, v, a = (ca.SX.sym(n, 3) for n in "xva")
    pb = ca.SX.sym("pb", len(POINT_PARAMETERS))
    env = ca.SX.sym("env", len(ENVIRONMENT_PARAMETERS))
    k = _split(pb, POINT_PARAMETERS)
    rho, g = env[0], env[1]
    rel = v - current_at(current, x[2], env)
    drag = -0.5 * rho * k["drag_area"] * smooth_norm(rel, FLOW_REGULARIZATION) * rel
    weight = (k["mass"] - rho * k["volume"]) * g * ca.DM([0, 0, 1])
    lift = 0.5 * rho * k["lift_area"] * (rel[0] ** 2 + rel[1] ** 2) * ca.DM([0, 0, 1])
    stiffness, mass = env[10], k["mass"] + k["added_mass"]
    damping = 2 * env[9] * ca.sqrt(stiffness * mass)  # of critical, its vertical mode
    bed = penetration_force(seabed, x, v, env, stiffness, damping, env[11])
    r = (k["mass"] + k["added_mass"]) * a - weight - drag - lift - bed
    return ca.Function("point_body", [x, v, a, pb, env], [r], ["x", "v", "a", "pb", "env"], ["r"])
