"""NPFEM cable element (docs/model.md §2): the laws of one two-node element, symbolically.

The element state is the global position of its two nodes, X = [x1; x2] [m], with their
velocities and accelerations. `element_function` returns a CasADi Function giving the
element's contribution to the nodal equations of motion,

    r = (M + Ma) A + C V + dU/dX - Fd - Fbg     [N, global frame, 6-vector],

so that the assembled nodal residual vanishes on a solution (Eq. 21), together with the
element tension [N] and strain energy [J]. The elastic force is the exact gradient of the
strain energy, so rigid motions carry no strain and no force.
"""

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .frames import Symbolic, smooth_norm
from .sea import ENVIRONMENT_PARAMETERS, CurrentProfile, Seabed, current_at, penetration_force

ELEMENT_PARAMETERS = (
    "length",  # unstretched element length L0 [m]
    "axial_stiffness",  # EA [N]
    "mass_per_length",  # mu [kg/m]
    "diameter",  # hydrodynamic diameter D [m]
    "added_mass_coefficient",  # Cm [-]
    "drag_normal",  # D0 (bare, fairing), Cn (crossflow) or table scale [-]
    "drag_tangential",  # D0 (bare, fairing), Ct (crossflow) or table scale [-]
    "damping_mass",  # Rayleigh b [1/s], on absolute velocity
    "damping_stiffness",  # Rayleigh c [s], on strain rate
    "feed_start",  # the material's speed along the element past node 1, unstretched [m/s]
    "feed_end",  # ... past node 2 (both 0 except in a section a winch pays out, §7.5)
)

FLOW_REGULARIZATION = 1e-6
"""delta [m/s] in |v| = sqrt(v.v + delta^2): keeps drag and its Jacobian finite at rest."""


@dataclass(frozen=True)
class DragLaw:
    """A drag coefficient law Cdn(alpha), Cdt(alpha) (docs/model.md §2.3).

    name: "bare" (Eq. 32), "fairing" (Eq. 33), "crossflow" (Cn sin^2, Ct cos^2) or "table".
    For "table", angle_deg [deg, 0..90], normal and tangential [-] are the tabulated values.
    """

    name: str
    angle_deg: tuple[float, ...] = ()
    normal: tuple[float, ...] = ()
    tangential: tuple[float, ...] = ()

    def coefficients(
        self,
        alpha: Symbolic,
        sin_a: Symbolic,
        cos_a: Symbolic,
        scale_n: Symbolic,
        scale_t: Symbolic,
    ) -> tuple[Symbolic, Symbolic]:
        """(Cdn, Cdt) at angle of attack alpha [rad] between element axis and flow."""
        if self.name == "bare":
            cdt = -0.019 + 0.0239 * cos_a + 0.02 * sin_a + 0.001 * (cos_a**2 - sin_a**2)
            return scale_n * sin_a**2, scale_t * cdt
        if self.name == "fairing":
            low = 0.273 + 0.827 * alpha**2
            small = alpha < np.pi / 6
            cdn = ca.if_else(small, low * sin_a, sin_a**2)
            cdt = ca.if_else(small, low * cos_a, sin_a * cos_a)
            return scale_n * cdn, scale_t * cdt
        if self.name == "crossflow":
            return scale_n * sin_a**2, scale_t * cos_a**2
        if self.name == "table":
            grid = [list(np.radians(self.angle_deg))]
            cn = ca.interpolant("cdn_table", "bspline", grid, list(self.normal))
            ct = ca.interpolant("cdt_table", "bspline", grid, list(self.tangential))
            return scale_n * cn(alpha), scale_t * ct(alpha)
        raise ValueError(f"unknown drag law {self.name!r}")


def tension_law(
    strain: Symbolic, axial_stiffness: Symbolic, compression: str, blend: float
) -> Symbolic:
    """Axial tension T(eps) [N].

    compression "bilateral": T = EA eps. "none" (tension-only): T = EA max(eps, 0), blended
    by a C1 quadratic on |eps| < blend, exact outside it (so T = 0 for eps <= -blend).
    """
    if compression == "bilateral":
        return axial_stiffness * strain
    inside = axial_stiffness * (strain + blend) ** 2 / (4 * blend)
    return ca.if_else(
        strain >= blend, axial_stiffness * strain, ca.if_else(strain <= -blend, 0, inside)
    )


def strain_energy_density(
    strain: Symbolic, axial_stiffness: Symbolic, compression: str, blend: float
) -> Symbolic:
    """Energy per unstretched length, the integral of T(eps) d eps [J/m]."""
    if compression == "bilateral":
        return 0.5 * axial_stiffness * strain**2
    taut = axial_stiffness * (strain**2 / 2 + blend**2 / 6)
    inside = axial_stiffness * (strain + blend) ** 3 / (12 * blend)
    return ca.if_else(strain >= blend, taut, ca.if_else(strain <= -blend, 0, inside))


@functools.cache  # a pure function of immutable settings: one build per distinct law
def element_function(
    drag: DragLaw,
    drag_speed: str = "total",
    compression: str = "none",
    blend: float = 1e-5,
    quadrature: int = 2,
    current: CurrentProfile | None = None,
    seabed: Seabed | None = None,
) -> ca.Function:
    """The element law as a CasADi Function (SX inside, ready to `map` over elements).

    Inputs: X, V, A [6: node 1 then node 2; m, m/s, m/s^2, global], pe [ELEMENT_PARAMETERS],
    env [ENVIRONMENT_PARAMETERS]. Outputs: r [6, N], tension [N], energy [J].
    drag_speed "total" applies Cd to |V|^2 (the paper's printed form), "component" to the
    squared normal / tangential components. `current`: a depth profile, evaluated at each
    quadrature point's depth (None: the uniform current of env, docs/model.md §2.7).
    `seabed`: the bed's push on each quadrature point that reaches it (§2.8).
    """
    if drag_speed not in ("total", "component"):
        raise ValueError(f"drag_speed must be 'total' or 'component', not {drag_speed!r}")
    X, V, A = (ca.SX.sym(n, 6) for n in "XVA")
    pe = ca.SX.sym("pe", len(ELEMENT_PARAMETERS))
    env = ca.SX.sym("env", len(ENVIRONMENT_PARAMETERS))
    L0, EA, mu, D, Cm, c_n, c_t, b_damp, c_damp, f1, f2 = (pe[i] for i in range(pe.numel()))
    rho, g = env[0], env[1]

    x1, x2 = X[:3], X[3:]
    delta = x2 - x1
    length = ca.norm_2(delta)
    t = delta / length
    strain = length / L0 - 1
    energy = L0 * strain_energy_density(strain, EA, compression, blend)
    eps, ea = ca.SX.sym("eps"), ca.SX.sym("ea")
    law = tension_law(eps, ea, compression, blend)
    tension, slope = ca.Function("tension", [eps, ea], [law, ca.jacobian(law, eps)])(strain, EA)
    elastic = tension * ca.vertcat(-t, t)  # dU/dX: T(eps) = dW/d eps, d eps/dX = [-t; t] / L0

    area = np.pi * D**2 / 4
    m_struct, m_added = mu * L0 / 6, Cm * rho * area * L0 / 6

    def mass_times(W: ca.SX) -> ca.SX:
        """(M + Ma) W without forming the matrices: M = mu L0/6 [[2I, I], [I, 2I]],
        Ma the same with Cm rho A L0 and the normal projector P = I - t t^T."""
        w1, w2 = 2 * W[:3] + W[3:], W[:3] + 2 * W[3:]
        return ca.vertcat(
            m_struct * w1 + m_added * (w1 - t * ca.dot(t, w1)),
            m_struct * w2 + m_added * (w2 - t * ca.dot(t, w2)),
        )

    # the material's velocity is the nodes' plus its feed along t (a winch paying out, §7.5)
    feed = (1 + strain) * t
    stretch_rate = ca.dot(t, V[:3] - V[3:]) + (f1 - f2) * (1 + strain)  # [m/s], of material
    strain_rate_force = slope / L0 * stretch_rate * ca.vertcat(t, -t)  # K V
    damped = c_damp * strain_rate_force  # and b M V, with the inertia: M (A + b V)

    # drag: Gauss-Legendre quadrature of N^T f(zeta) L along the element
    zeta, weight = np.polynomial.legendre.leggauss(quadrature)
    zeta, weight = (zeta + 1) / 2, weight / 2
    drag_force, bed_force = ca.SX.zeros(6), ca.SX.zeros(6)
    for z, w in zip(zeta, weight, strict=True):
        water = current_at(current, (1 - z) * X[2] + z * X[5], env)  # at this point's depth
        material = (1 - z) * V[:3] + z * V[3:] + ((1 - z) * f1 + z * f2) * feed
        flow = material - water  # relative velocity [m/s]
        vt = ca.dot(t, flow)
        vn_vec = flow - vt * t
        speed = smooth_norm(flow, FLOW_REGULARIZATION)
        vn = smooth_norm(vn_vec, FLOW_REGULARIZATION)
        vt_abs = ca.sqrt(vt**2 + FLOW_REGULARIZATION**2)
        alpha = ca.atan2(vn, vt_abs)
        cdn, cdt = drag.coefficients(alpha, vn / speed, vt_abs / speed, c_n, c_t)
        sq_n, sq_t = (speed**2, speed**2) if drag_speed == "total" else (vn**2, vt_abs**2)
        f = -0.5 * rho * D * (cdn * sq_n * vn_vec / vn + cdt * sq_t * (vt / vt_abs) * t)
        drag_force += w * length * ca.vertcat((1 - z) * f, z * f)
        if seabed is not None:  # per unit length, on the stretched length like drag
            k, ratio = env[8], env[9]
            point, speed_q = (1 - z) * X[:3] + z * X[3:], (1 - z) * V[:3] + z * V[3:]
            c = 2 * ratio * ca.sqrt(k * (mu + Cm * rho * area))  # critical: 2 sqrt(k m)
            bed = penetration_force(seabed, point, speed_q, env, k, c)
            bed_force += w * length * ca.vertcat((1 - z) * bed, z * bed)

    wet_weight = (mu - rho * area) * g  # [N/m]
    gravity = wet_weight * L0 / 2 * ca.DM([0, 0, 1, 0, 0, 1])
    r = mass_times(A + b_damp * V) + damped + elastic - drag_force - bed_force - gravity
    return ca.Function(
        "cable_element",
        [X, V, A, pe, env],
        [r, tension, energy],
        ["X", "V", "A", "pe", "env"],
        ["r", "tension", "energy"],
    )
